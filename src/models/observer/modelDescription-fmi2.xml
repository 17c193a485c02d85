<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Observer" guid="{88420460-3398-bbf7-324b-ab74b56d03ac}" description="Higher-order sliding-mode observer (Nehaoua et al. 2013, section IV, eqs 25-29, corrected): states, driver torque and rack force from the measured column angle and rack position" generationTool="eps_testbed 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Observer" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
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
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000" offset="0"/>
      <DisplayUnit name="km/h" factor="3.6" offset="0"/>
    </Unit>
    <Unit name="m/s4">
      <BaseUnit m="1" s="-4"/>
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
    <Unit name="rad/s4">
      <BaseUnit s="-4" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000" offset="0"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: a value clamped, a limit exceeded"/>
    <Category name="logStatusDiscard" description="A step or call whose result was discarded"/>
    <Category name="logStatusError" description="Errors: invalid arguments, calls in the wrong state, invalid parameters"/>
    <Category name="logStatusFatal" description="Fatal errors: internal failures"/>
    <Category name="logEvents" description="Information on state changes of the instance"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="12" stepSize="0.005"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelAngleMeasured" valueReference="1" description="Measured steering-wheel (column) angle y1 = θc" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="rackPositionMeasured" valueReference="2" description="Measured rack position y2 = ur" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="assistCurrent" valueReference="3" description="Assist motor current ia (known input of eq 20)" causality="input" variability="continuous">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelSpeedEstimated" valueReference="4" description="Estimated steering-wheel speed" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelAngleEstimated" valueReference="5" description="Estimated steering-wheel angle" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="rackSpeedEstimated" valueReference="6" description="Estimated rack speed" causality="output" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="rackPositionEstimated" valueReference="7" description="Estimated rack position" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="driverTorqueEstimated" valueReference="8" description="Estimated driver torque Td (unknown input, eq 29)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="rackForceEstimated" valueReference="9" description="Estimated rack force Fr (unknown input, eq 29), positive resisting +rackPosition" causality="output" variability="continuous">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="columnInertia" valueReference="10" description="Steering wheel and column inertia Jc" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="0.04" min="0.00001" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="columnDamping" valueReference="11" description="Column viscous damping βc" causality="parameter" variability="fixed">
      <Real unit="N.m.s/rad" start="0.361001" min="0" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="torsionBarStiffness" valueReference="12" description="Torsion-bar stiffness Kc" causality="parameter" variability="fixed">
      <Real unit="N.m/rad" start="172" min="1" max="100000"/>
    </ScalarVariable>
    <ScalarVariable name="pinionRadius" valueReference="13" description="Pinion radius rp" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0071" min="0.001" max="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="rackMass" valueReference="14" description="Rack mass with reflected wheels mr" causality="parameter" variability="fixed">
      <Real unit="kg" start="32" min="0.1" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="rackDamping" valueReference="15" description="Rack viscous damping βr" causality="parameter" variability="fixed">
      <Real unit="N.s/m" start="3820" min="0" max="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="assistMotorInertia" valueReference="16" description="Assist motor inertia Ja" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="0.00045" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="assistMotorDamping" valueReference="17" description="Assist motor viscous damping βa" causality="parameter" variability="fixed">
      <Real unit="N.m.s/rad" start="0.002608437" min="0" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="assistGearRatio" valueReference="18" description="Assist motor to pinion reduction ratio Na" causality="parameter" variability="fixed">
      <Real start="15.93369" min="0.1" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="assistMotorTorqueConstant" valueReference="19" description="Assist motor torque constant kt,a" causality="parameter" variability="fixed">
      <Real unit="N.m/A" start="0.05" min="0" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="columnPole1" valueReference="20" description="First pole of A − LC assigned to the column block (θ̇c, θc)" causality="parameter" variability="fixed">
      <Real unit="1/s" start="-8" min="-10000" max="-0.001"/>
    </ScalarVariable>
    <ScalarVariable name="columnPole2" valueReference="21" description="Second pole of the column block" causality="parameter" variability="fixed">
      <Real unit="1/s" start="-10" min="-10000" max="-0.001"/>
    </ScalarVariable>
    <ScalarVariable name="rackPole1" valueReference="22" description="First pole of A − LC assigned to the rack block (u̇r, ur)" causality="parameter" variability="fixed">
      <Real unit="1/s" start="-8" min="-10000" max="-0.001"/>
    </ScalarVariable>
    <ScalarVariable name="rackPole2" valueReference="23" description="Second pole of the rack block" causality="parameter" variability="fixed">
      <Real unit="1/s" start="-12" min="-10000" max="-0.001"/>
    </ScalarVariable>
    <ScalarVariable name="differentiatorGainAngle" valueReference="24" description="Levant differentiator gain M1 of the angle channel (bound of the 4th derivative of the output error)" causality="parameter" variability="fixed">
      <Real unit="rad/s4" start="20000" min="0.000001" max="1000000000000"/>
    </ScalarVariable>
    <ScalarVariable name="differentiatorGainRack" valueReference="25" description="Levant differentiator gain M2 of the rack channel" causality="parameter" variability="fixed">
      <Real unit="m/s4" start="20" min="0.000000001" max="1000000000"/>
    </ScalarVariable>
    <ScalarVariable name="observerStep" valueReference="26" description="Internal step τ of the observer (paper: 5 ms); updates happen on the grid k·τ from the start time" causality="parameter" variability="fixed">
      <Real unit="s" displayUnit="ms" start="0.005" min="0.00001" max="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelSpeedInitialEstimate" valueReference="27" description="Initial estimate of the steering-wheel speed (paper x0)" causality="parameter" variability="fixed">
      <Real unit="rad/s" start="0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelAngleInitialEstimate" valueReference="28" description="Initial estimate of the steering-wheel angle (paper x0 = 0.5 rad)" causality="parameter" variability="fixed">
      <Real unit="rad" displayUnit="deg" start="0.5" min="-20" max="20"/>
    </ScalarVariable>
    <ScalarVariable name="rackSpeedInitialEstimate" valueReference="29" description="Initial estimate of the rack speed (paper x0)" causality="parameter" variability="fixed">
      <Real unit="m/s" start="0" min="-2" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="rackPositionInitialEstimate" valueReference="30" description="Initial estimate of the rack position (paper x0 = 5 mm)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.005" min="-0.2" max="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="torsionBarTorqueEstimated" valueReference="31" description="Virtual torque sensor: the torsion-bar torque of the state estimate, Kc·(θ̂c − ûr/rp) (eq 16); unlike T̂d it holds no column inertia or damping torque" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies="" dependenciesKind=""/>
      <Unknown index="6" dependencies="" dependenciesKind=""/>
      <Unknown index="7" dependencies="" dependenciesKind=""/>
      <Unknown index="8" dependencies="" dependenciesKind=""/>
      <Unknown index="9" dependencies="" dependenciesKind=""/>
      <Unknown index="10" dependencies="" dependenciesKind=""/>
      <Unknown index="32" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="32"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
