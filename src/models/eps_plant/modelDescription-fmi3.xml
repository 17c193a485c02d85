<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="EpsPlant" instantiationToken="{543f1819-7359-5249-76c3-07f445028336}" description="Electric power steering simulator dynamics (Nehaoua et al. 2013, eqs 15-24): column, torsion bar, assist motor, rack, ball screw, belt and load motor" generationTool="eps_testbed 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="EpsPlant" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canBeInstantiatedOnlyOncePerProcess="false" hasEventMode="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="kN" factor="0.001" offset="0"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N.m/A">
      <BaseUnit kg="1" m="2" s="-2" A="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/A">
      <BaseUnit kg="1" m="1" s="-2" A="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000" offset="0"/>
    </Unit>
    <Unit name="m/rev">
      <BaseUnit m="1" rad="-1" factor="1.5915494309189535e-1"/>
      <DisplayUnit name="mm/rev" factor="1000" offset="0"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000" offset="0"/>
      <DisplayUnit name="km/h" factor="3.6" offset="0"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232" offset="0"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232" offset="0"/>
      <DisplayUnit name="rpm" factor="9.549296585513721" offset="0"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000" offset="0"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="RackLoad">
      <Item name="loadMotor" value="1" description="Load motor, belt and ball screw on the rack (eq 24); rackForce is computed"/>
      <Item name="external" value="2" description="No load motor; the rack load is the input rackForceExternal (eq 20)"/>
    </EnumerationType>
    <EnumerationType name="IntegrationMethod">
      <Item name="exactZeroOrderHold" value="1" description="Exact discretisation for inputs held over the step (matrix exponential)"/>
      <Item name="rungeKutta4" value="2" description="Classical Runge-Kutta 4 at integrationStep, as in the paper"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: a value clamped, a limit exceeded"/>
    <Category name="logStatusDiscard" description="A step or call whose result was discarded"/>
    <Category name="logStatusError" description="Errors: invalid arguments, calls in the wrong state, invalid parameters"/>
    <Category name="logStatusFatal" description="Fatal errors: internal failures"/>
    <Category name="logEvents" description="Information on state changes of the instance"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="driverTorque" valueReference="1" description="Driver torque Td on the steering wheel (eq 15)" causality="input" variability="continuous" unit="N.m" start="0"/>
    <Float64 name="assistCurrent" valueReference="2" description="Assist motor current ia (eq 17)" causality="input" variability="continuous" unit="A" start="0"/>
    <Float64 name="loadCurrent" valueReference="3" description="Load motor current il (eq 22); positive pushes the rack towards +rackPosition" causality="input" variability="continuous" unit="A" start="0"/>
    <Float64 name="rackForceExternal" valueReference="4" description="Rack load Fr when rackLoad = external (eq 20), positive resisting +rackPosition; ignored otherwise" causality="input" variability="continuous" unit="N" displayUnit="kN" start="0"/>
    <Float64 name="steeringWheelAngle" valueReference="5" description="Steering-wheel (column) angle θc" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="steeringWheelSpeed" valueReference="6" description="Steering-wheel (column) speed dθc/dt" causality="output" variability="continuous" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="rackPosition" valueReference="7" description="Rack position ur, positive towards the vehicle's left (steers right)" causality="output" variability="continuous" unit="m" displayUnit="mm"/>
    <Float64 name="rackSpeed" valueReference="8" description="Rack speed dur/dt" causality="output" variability="continuous" unit="m/s" displayUnit="mm/s"/>
    <Float64 name="torsionBarTorque" valueReference="9" description="Torsion-bar (torque-sensor) torque Tcc = Kc (θc − ur/rp) (eq 16)" causality="output" variability="continuous" unit="N.m"/>
    <Float64 name="rackForce" valueReference="10" description="Load force on the rack Fr, positive resisting +rackPosition (eqs 18-22); from the screw side with rackLoad = loadMotor, equal to rackForceExternal otherwise" causality="output" variability="continuous" unit="N" displayUnit="kN"/>
    <Float64 name="rackAcceleration" valueReference="11" description="Rack acceleration d²ur/dt²" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="assistMotorAngle" valueReference="12" description="Assist motor angle θa = (Na/rp) ur (eq 17)" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="assistMotorSpeed" valueReference="13" description="Assist motor speed dθa/dt" causality="output" variability="continuous" unit="rad/s" displayUnit="rpm"/>
    <Float64 name="loadMotorAngle" valueReference="14" description="Load motor angle θl = Nl (2π/p) ur (eq 22)" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="loadMotorSpeed" valueReference="15" description="Load motor speed dθl/dt" causality="output" variability="continuous" unit="rad/s" displayUnit="rpm"/>
    <Boolean name="rackEndStopReached" valueReference="16" description="True while |rackPosition| exceeds rackTravelLimit (a warning is logged when it starts)" causality="output" variability="discrete"/>
    <Float64 name="loadForceGain" valueReference="17" description="Quasi-static rack force per load-motor current, dFr/dil = −2πη·Nl·kt,l/p (negative: a positive current pushes the rack towards +rackPosition)" causality="calculatedParameter" variability="fixed" unit="N/A"/>
    <Float64 name="rackEquivalentMass" valueReference="18" description="meq = mr + Na²·Ja/rp² (eq 19)" causality="calculatedParameter" variability="fixed" unit="kg"/>
    <Float64 name="rackEquivalentDamping" valueReference="19" description="βeq = βr + Na²·βa/rp² (eq 19)" causality="calculatedParameter" variability="fixed" unit="N.s/m"/>
    <Float64 name="columnInertia" valueReference="20" description="Steering wheel and column inertia Jc" causality="parameter" variability="fixed" unit="kg.m2" start="0.04" min="0.00001" max="10"/>
    <Float64 name="columnDamping" valueReference="21" description="Column viscous damping βc" causality="parameter" variability="fixed" unit="N.m.s/rad" start="0.361001" min="0" max="100"/>
    <Float64 name="torsionBarStiffness" valueReference="22" description="Torsion-bar stiffness Kc" causality="parameter" variability="fixed" unit="N.m/rad" start="172" min="1" max="100000"/>
    <Float64 name="pinionRadius" valueReference="23" description="Pinion radius rp" causality="parameter" variability="fixed" unit="m" displayUnit="mm" start="0.0071" min="0.001" max="0.05"/>
    <Float64 name="rackMass" valueReference="24" description="Rack mass with reflected wheels mr" causality="parameter" variability="fixed" unit="kg" start="32" min="0.1" max="1000"/>
    <Float64 name="rackDamping" valueReference="25" description="Rack viscous damping βr" causality="parameter" variability="fixed" unit="N.s/m" start="3820" min="0" max="1000000"/>
    <Float64 name="assistMotorInertia" valueReference="26" description="Assist motor inertia Ja" causality="parameter" variability="fixed" unit="kg.m2" start="0.00045" min="0" max="1"/>
    <Float64 name="assistMotorDamping" valueReference="27" description="Assist motor viscous damping βa" causality="parameter" variability="fixed" unit="N.m.s/rad" start="0.002608437" min="0" max="10"/>
    <Float64 name="assistGearRatio" valueReference="28" description="Assist motor to pinion reduction ratio Na" causality="parameter" variability="fixed" start="15.93369" min="0.1" max="1000"/>
    <Float64 name="assistMotorTorqueConstant" valueReference="29" description="Assist motor torque constant kt,a" causality="parameter" variability="fixed" unit="N.m/A" start="0.05" min="0" max="10"/>
    <Float64 name="loadMotorInertia" valueReference="30" description="Load motor inertia Jl" causality="parameter" variability="fixed" unit="kg.m2" start="0.00015" min="0" max="1"/>
    <Float64 name="loadMotorDamping" valueReference="31" description="Load motor viscous damping βl" causality="parameter" variability="fixed" unit="N.m.s/rad" start="0.001" min="0" max="10"/>
    <Float64 name="screwInertia" valueReference="32" description="Ball-screw inertia Js" causality="parameter" variability="fixed" unit="kg.m2" start="0.00015" min="0" max="1"/>
    <Float64 name="screwDamping" valueReference="33" description="Ball-screw viscous damping βs" causality="parameter" variability="fixed" unit="N.m.s/rad" start="0.001" min="0" max="10"/>
    <Float64 name="beltRatio" valueReference="34" description="Belt reduction ratio Nl (θl = Nl θs)" causality="parameter" variability="fixed" start="3" min="0.1" max="100"/>
    <Float64 name="screwLead" valueReference="35" description="Ball-screw lead p" causality="parameter" variability="fixed" unit="m/rev" displayUnit="mm/rev" start="0.005" min="0.0001" max="0.1"/>
    <Float64 name="screwEfficiency" valueReference="36" description="Ball-screw efficiency η" causality="parameter" variability="fixed" start="0.9" min="0.1" max="1"/>
    <Float64 name="loadMotorTorqueConstant" valueReference="37" description="Load motor torque constant kt,l" causality="parameter" variability="fixed" unit="N.m/A" start="0.8" min="0" max="100"/>
    <Float64 name="rackTravelLimit" valueReference="38" description="Rack end stop: |rackPosition| beyond this raises rackEndStopReached and a warning" causality="parameter" variability="fixed" unit="m" displayUnit="mm" start="0.08" min="0.001" max="1"/>
    <Float64 name="steeringWheelAngleInitial" valueReference="39" description="Initial steering-wheel angle" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" start="0" min="-20" max="20"/>
    <Float64 name="steeringWheelSpeedInitial" valueReference="40" description="Initial steering-wheel speed" causality="parameter" variability="fixed" unit="rad/s" displayUnit="deg/s" start="0" min="-100" max="100"/>
    <Float64 name="rackPositionInitial" valueReference="41" description="Initial rack position" causality="parameter" variability="fixed" unit="m" displayUnit="mm" start="0" min="-0.2" max="0.2"/>
    <Float64 name="rackSpeedInitial" valueReference="42" description="Initial rack speed" causality="parameter" variability="fixed" unit="m/s" displayUnit="mm/s" start="0" min="-2" max="2"/>
    <Enumeration name="rackLoad" valueReference="43" description="What loads the rack: the load motor (eq 24) or an external force (eq 20)" causality="parameter" variability="fixed" declaredType="RackLoad" start="1"/>
    <Enumeration name="integrationMethod" valueReference="44" description="Internal integrator: exact zero-order hold (default; exact for inputs held over a step) or RK4" causality="parameter" variability="fixed" declaredType="IntegrationMethod" start="1"/>
    <Float64 name="integrationStep" valueReference="45" description="Internal integration step; communication steps are split into steps of this length and a shorter remainder" causality="parameter" variability="fixed" unit="s" displayUnit="ms" start="0.001" min="0.000001" max="1"/>
    <Float64 name="loadSideMass" valueReference="46" description="Load-side inertia at the rack, ml = (2π/p)²·η·(Js + Nl²·Jl): the screw side of eq (22) is Fr = ml·ür + bl·u̇r + loadForceGain·il" causality="calculatedParameter" variability="fixed" unit="kg"/>
    <Float64 name="loadSideDamping" valueReference="47" description="Load-side damping at the rack, bl = (2π/p)²·η·(βs + Nl²·βl)" causality="calculatedParameter" variability="fixed" unit="N.s/m"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="5" dependencies="" dependenciesKind=""/>
    <Output valueReference="6" dependencies="" dependenciesKind=""/>
    <Output valueReference="7" dependencies="" dependenciesKind=""/>
    <Output valueReference="8" dependencies="" dependenciesKind=""/>
    <Output valueReference="9" dependencies="" dependenciesKind=""/>
    <Output valueReference="10" dependencies="2 3 4" dependenciesKind="dependent dependent dependent"/>
    <Output valueReference="11" dependencies="2 3 4" dependenciesKind="dependent dependent dependent"/>
    <Output valueReference="12" dependencies="" dependenciesKind=""/>
    <Output valueReference="13" dependencies="" dependenciesKind=""/>
    <Output valueReference="14" dependencies="" dependenciesKind=""/>
    <Output valueReference="15" dependencies="" dependenciesKind=""/>
    <Output valueReference="16" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="17"/>
    <InitialUnknown valueReference="18"/>
    <InitialUnknown valueReference="19"/>
    <InitialUnknown valueReference="46"/>
    <InitialUnknown valueReference="47"/>
  </ModelStructure>
</fmiModelDescription>
