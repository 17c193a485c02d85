<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Vehicle" guid="{50617cd0-ddce-f8ad-b5fa-21dbcc37a5f7}" description="Vehicle (Nehaoua et al. 2013, section V-C): five degrees of freedom (longitudinal, lateral, yaw, roll, pitch), E90-like parameters, PAC2002 rear tyres, front tyre wrench from FrontAssembly, speed PI, RK4" generationTool="eps_testbed 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Vehicle" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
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
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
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
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: a value clamped, a limit exceeded"/>
    <Category name="logStatusDiscard" description="A step or call whose result was discarded"/>
    <Category name="logStatusError" description="Errors: invalid arguments, calls in the wrong state, invalid parameters"/>
    <Category name="logStatusFatal" description="Fatal errors: internal failures"/>
    <Category name="logEvents" description="Information on state changes of the instance"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="tyreForceXFrontLeft" valueReference="1" description="Road-on-tyre force of the front-left wheel along the vehicle x axis (FrontAssembly)" causality="input" variability="continuous">
      <Real unit="N" displayUnit="kN" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tyreForceYFrontLeft" valueReference="2" description="Road-on-tyre force of the front-left wheel along the vehicle y axis (left)" causality="input" variability="continuous">
      <Real unit="N" displayUnit="kN" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tyreMomentZFrontLeft" valueReference="3" description="Road-on-tyre moment of the front-left wheel about the vertical" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tyreForceXFrontRight" valueReference="4" description="Road-on-tyre force of the front-right wheel along the vehicle x axis" causality="input" variability="continuous">
      <Real unit="N" displayUnit="kN" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tyreForceYFrontRight" valueReference="5" description="Road-on-tyre force of the front-right wheel along the vehicle y axis" causality="input" variability="continuous">
      <Real unit="N" displayUnit="kN" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tyreMomentZFrontRight" valueReference="6" description="Road-on-tyre moment of the front-right wheel about the vertical" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="longitudinalSpeedReference" valueReference="7" description="Speed the drive/brake controller tracks (Driver: the track's speed profile)" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="km/h" start="0" min="-20" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="roadFriction" valueReference="8" description="Road friction factor of the rear tyres (scales LMUX, LMUY), as FrontAssembly's for the front" causality="input" variability="continuous">
      <Real start="1" min="0.05" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="longitudinalSpeed" valueReference="9" description="Longitudinal speed u at the centre of gravity, body axes" causality="output" variability="continuous">
      <Real unit="m/s" displayUnit="km/h"/>
    </ScalarVariable>
    <ScalarVariable name="lateralSpeed" valueReference="10" description="Lateral speed v at the centre of gravity, body axes (positive to the left)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="yawRate" valueReference="11" description="Yaw rate r (positive turning left)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="wheelLoadFrontLeft" valueReference="12" description="Vertical load Fz of the front-left tyre (road on tyre, positive up)" causality="output" variability="continuous">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="wheelLoadFrontRight" valueReference="13" description="Vertical load Fz of the front-right tyre" causality="output" variability="continuous">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="wheelLoadRearLeft" valueReference="14" description="Vertical load Fz of the rear-left tyre" causality="output" variability="continuous">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="wheelLoadRearRight" valueReference="15" description="Vertical load Fz of the rear-right tyre" causality="output" variability="continuous">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="positionX" valueReference="16" description="Position X of the centre of gravity, earth axes" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="positionY" valueReference="17" description="Position Y of the centre of gravity, earth axes" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="yawAngle" valueReference="18" description="Heading ψ (positive turning left from +X)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="rollAngle" valueReference="19" description="Body roll φ (positive: leaning right)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="pitchAngle" valueReference="20" description="Body pitch θ (positive: nose down)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="longitudinalAcceleration" valueReference="21" description="a_x = u̇ − v r at the end of the last internal step" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="lateralAcceleration" valueReference="22" description="a_y = v̇ + u r at the end of the last internal step (positive to the left)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="driveForce" valueReference="23" description="Drive (positive) or brake force of the speed controller, at the rear contact points" causality="output" variability="continuous">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="slipAngleRearLeft" valueReference="24" description="Slip angle α of the rear-left tyre (ISO: Fy &lt; 0 for α &gt; 0)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="slipAngleRearRight" valueReference="25" description="Slip angle α of the rear-right tyre" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="mass" valueReference="26" description="Total mass m" causality="parameter" variability="fixed">
      <Real unit="kg" start="1600" min="100" max="100000"/>
    </ScalarVariable>
    <ScalarVariable name="sprungMass" valueReference="27" description="Sprung (body) mass m_s" causality="parameter" variability="fixed">
      <Real unit="kg" start="1442.1" min="10" max="100000"/>
    </ScalarVariable>
    <ScalarVariable name="rollInertia" valueReference="28" description="Body roll inertia Ixx" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="572" min="1" max="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="pitchInertia" valueReference="29" description="Body pitch inertia Iyy" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="2487" min="1" max="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="yawInertia" valueReference="30" description="Yaw inertia Iz" causality="parameter" variability="fixed">
      <Real unit="kg.m2" start="2768" min="1" max="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="frontAxleDistance" valueReference="31" description="Distance lf from the centre of gravity forward to the front axle" causality="parameter" variability="fixed">
      <Real unit="m" start="1.371" min="0.1" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="rearAxleDistance" valueReference="32" description="Distance lr from the centre of gravity back to the rear axle" causality="parameter" variability="fixed">
      <Real unit="m" start="1.389" min="0.1" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="frontTrack" valueReference="33" description="Front track tf" causality="parameter" variability="fixed">
      <Real unit="m" start="1.5" min="0.3" max="5"/>
    </ScalarVariable>
    <ScalarVariable name="rearTrack" valueReference="34" description="Rear track tr" causality="parameter" variability="fixed">
      <Real unit="m" start="1.51" min="0.3" max="5"/>
    </ScalarVariable>
    <ScalarVariable name="rollArm" valueReference="35" description="Height h_φ of the centre of gravity above the roll axis" causality="parameter" variability="fixed">
      <Real unit="m" start="0.44" min="0" max="3"/>
    </ScalarVariable>
    <ScalarVariable name="pitchArm" valueReference="36" description="Height h_θ of the centre of gravity above the pitch axis" causality="parameter" variability="fixed">
      <Real unit="m" start="0.45" min="0" max="3"/>
    </ScalarVariable>
    <ScalarVariable name="rollCentreHeightFront" valueReference="37" description="Front roll-centre height h_rc,f (geometric load transfer)" causality="parameter" variability="fixed">
      <Real unit="m" start="0.08" min="-1" max="3"/>
    </ScalarVariable>
    <ScalarVariable name="rollCentreHeightRear" valueReference="38" description="Rear roll-centre height h_rc,r" causality="parameter" variability="fixed">
      <Real unit="m" start="0.12" min="-1" max="3"/>
    </ScalarVariable>
    <ScalarVariable name="rollStiffness" valueReference="39" description="Total roll stiffness Kφ" causality="parameter" variability="fixed">
      <Real unit="N.m/rad" start="75000" min="1" max="100000000"/>
    </ScalarVariable>
    <ScalarVariable name="rollStiffnessFrontShare" valueReference="40" description="Front axle's share of Kφ and Cφ" causality="parameter" variability="fixed">
      <Real start="0.6" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="rollDamping" valueReference="41" description="Total roll damping Cφ" causality="parameter" variability="fixed">
      <Real unit="N.m.s/rad" start="6000" min="0" max="10000000"/>
    </ScalarVariable>
    <ScalarVariable name="wheelRateFront" valueReference="42" description="Front wheel rate k_w,f" causality="parameter" variability="fixed">
      <Real unit="N/m" start="26000" min="1" max="100000000"/>
    </ScalarVariable>
    <ScalarVariable name="wheelRateRear" valueReference="43" description="Rear wheel rate k_w,r" causality="parameter" variability="fixed">
      <Real unit="N/m" start="30000" min="1" max="100000000"/>
    </ScalarVariable>
    <ScalarVariable name="wheelDampingFront" valueReference="44" description="Front wheel damping c_w,f" causality="parameter" variability="fixed">
      <Real unit="N.s/m" start="2500" min="0" max="10000000"/>
    </ScalarVariable>
    <ScalarVariable name="wheelDampingRear" valueReference="45" description="Rear wheel damping c_w,r" causality="parameter" variability="fixed">
      <Real unit="N.s/m" start="2500" min="0" max="10000000"/>
    </ScalarVariable>
    <ScalarVariable name="dragCoefficient" valueReference="46" description="Aerodynamic drag ½ρ·Cd·A" causality="parameter" variability="fixed">
      <Real unit="kg/m" start="0.38" min="0" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="rollingResistance" valueReference="47" description="Rolling resistance coefficient f_r" causality="parameter" variability="fixed">
      <Real start="0.012" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="tyreFile" valueReference="48" description="PAC2002 (MF 5.2) tyre property file of the rear tyres: a path relative to the FMU's resources folder, or absolute" causality="parameter" variability="fixed">
      <String start="tires/Sedan_Pac02Tire.tir"/>
    </ScalarVariable>
    <ScalarVariable name="speedControl" valueReference="49" description="Track longitudinalSpeedReference with the drive/brake PI (false: coast, no drive force)" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="speedProportionalGain" valueReference="50" description="Kp of the speed PI" causality="parameter" variability="fixed">
      <Real unit="N.s/m" start="3200" min="0" max="10000000"/>
    </ScalarVariable>
    <ScalarVariable name="speedIntegralGain" valueReference="51" description="Ki of the speed PI" causality="parameter" variability="fixed">
      <Real unit="N/m" start="800" min="0" max="10000000"/>
    </ScalarVariable>
    <ScalarVariable name="driveForceLimit" valueReference="52" description="Largest drive force" causality="parameter" variability="fixed">
      <Real unit="N" start="6000" min="0" max="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="brakeForceLimit" valueReference="53" description="Largest brake force" causality="parameter" variability="fixed">
      <Real unit="N" start="12000" min="0" max="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="integrationStep" valueReference="54" description="RK4 step (paper: 10 ms); communication steps are split into steps of this length and a shorter remainder" causality="parameter" variability="fixed">
      <Real unit="s" displayUnit="ms" start="0.01" min="0.00001" max="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="longitudinalSpeedInitial" valueReference="55" description="Initial longitudinal speed u" causality="parameter" variability="fixed">
      <Real unit="m/s" displayUnit="km/h" start="0" min="-20" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="positionXInitial" valueReference="56" description="Initial X" causality="parameter" variability="fixed">
      <Real unit="m" start="0" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="positionYInitial" valueReference="57" description="Initial Y" causality="parameter" variability="fixed">
      <Real unit="m" start="0" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="yawAngleInitial" valueReference="58" description="Initial heading ψ" causality="parameter" variability="fixed">
      <Real unit="rad" displayUnit="deg" start="0" min="-10" max="10"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="10" dependencies="" dependenciesKind=""/>
      <Unknown index="11" dependencies="" dependenciesKind=""/>
      <Unknown index="12" dependencies="" dependenciesKind=""/>
      <Unknown index="13" dependencies="" dependenciesKind=""/>
      <Unknown index="14" dependencies="" dependenciesKind=""/>
      <Unknown index="15" dependencies="" dependenciesKind=""/>
      <Unknown index="16" dependencies="" dependenciesKind=""/>
      <Unknown index="17" dependencies="" dependenciesKind=""/>
      <Unknown index="18" dependencies="" dependenciesKind=""/>
      <Unknown index="19" dependencies="" dependenciesKind=""/>
      <Unknown index="20" dependencies="" dependenciesKind=""/>
      <Unknown index="21" dependencies="" dependenciesKind=""/>
      <Unknown index="22" dependencies="" dependenciesKind=""/>
      <Unknown index="23" dependencies="" dependenciesKind=""/>
      <Unknown index="24" dependencies="" dependenciesKind=""/>
      <Unknown index="25" dependencies="" dependenciesKind=""/>
      <Unknown index="26" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
