<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="AssistController" guid="{947ed5fa-d71c-19ec-88f8-a740617155f0}" description="EPS assistance law (Nehaoua et al. 2013, section II-6): speed-dependent boost curve on the torque sensor, the observer's driver-torque estimate or its torsion-bar torque estimate (a virtual torque sensor), phase-lead compensation, damping, active return, current and rate limits" generationTool="eps_testbed 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="AssistController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="A/s">
      <BaseUnit s="-1" A="1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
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
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000" offset="0"/>
      <DisplayUnit name="km/h" factor="3.6" offset="0"/>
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
    <SimpleType name="TorqueSource" description="1 = torqueSensor: The measured torsion-bar torque (torsionBarTorqueMeasured), as a production EPS; 2 = driverTorqueEstimate: The Observer's driver-torque estimate (driverTorqueEstimated); 3 = torsionBarTorqueEstimate: A virtual torque sensor: the torsion-bar torque of the Observer's state estimate (torsionBarTorqueEstimated), free of the column's inertial torque">
      <Integer min="1" max="3"/>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: a value clamped, a limit exceeded"/>
    <Category name="logStatusDiscard" description="A step or call whose result was discarded"/>
    <Category name="logStatusError" description="Errors: invalid arguments, calls in the wrong state, invalid parameters"/>
    <Category name="logStatusFatal" description="Fatal errors: internal failures"/>
    <Category name="logEvents" description="Information on state changes of the instance"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="12" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="torsionBarTorqueMeasured" valueReference="1" description="Torque-sensor reading Tcc (HardwareAdapter), positive turning +steeringWheelAngle" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="driverTorqueEstimated" valueReference="2" description="Driver-torque estimate T̂d (Observer)" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelSpeedMeasured" valueReference="3" description="Steering-wheel speed θ̇c (HardwareAdapter), for the damping" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelAngleMeasured" valueReference="4" description="Steering-wheel angle θc (HardwareAdapter), for the active return" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="longitudinalSpeed" valueReference="5" description="Vehicle speed u (Vehicle; 0 in parking), selects the boost curve's column" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="km/h" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="assistEnabled" valueReference="6" description="Assist on; switching fades the assist in or out over assistFadeTime" causality="input" variability="discrete">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="assistCurrentReference" valueReference="7" description="Assist-motor current reference ia (to HardwareAdapter, or EpsPlant's assistCurrent)" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="assistTorque" valueReference="8" description="Assist torque at the pinion the current stands for, Na·kt,a·ia" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="boostInputTorque" valueReference="9" description="The input torque after the compensation filter, F(T), at the last sample" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="assistWeight" valueReference="10" description="Fade weight w in [0, 1]" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="assistCurrentLimited" valueReference="11" description="True while the current or its rate is at its limit" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="torqueSource" valueReference="12" description="The torque the boost curve acts on" causality="parameter" variability="fixed">
      <Integer declaredType="TorqueSource" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="boostTable" valueReference="13" description="CSV of the boost curve: a line 'label, speeds...' (m/s), then rows 'inputTorque, assist at each speed' (N·m, assist at the pinion), input from 0 increasing, assist non-decreasing; relative to the FMU's resources folder, or absolute" causality="parameter" variability="fixed">
      <String start="assist/boost_curve.csv"/>
    </ScalarVariable>
    <ScalarVariable name="boostScale" valueReference="14" description="Factor s on the boost curve (compare laws without editing the table)" causality="parameter" variability="fixed">
      <Real start="1" min="0" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="compensationFilter" valueReference="15" description="Phase-lead filter on the torque channel (off: the boost curve on the raw torque)" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="leadZeroFrequency" valueReference="16" description="Zero of the lead filter fz (ωz = 2π·fz)" causality="parameter" variability="fixed">
      <Real unit="Hz" start="15" min="0.01" max="10000"/>
    </ScalarVariable>
    <ScalarVariable name="leadPoleFrequency" valueReference="17" description="Pole of the lead filter fp &gt; fz, below the controller's Nyquist frequency" causality="parameter" variability="fixed">
      <Real unit="Hz" start="60" min="0.01" max="10000"/>
    </ScalarVariable>
    <ScalarVariable name="dampingGain" valueReference="18" description="Kd: assist torque taken off per unit of steering-wheel speed" causality="parameter" variability="fixed">
      <Real unit="N.m.s/rad" start="0.1" min="0" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="activeReturnGain" valueReference="19" description="Kr: assist torque towards the centre per unit of steering-wheel angle at speed; 0: off" causality="parameter" variability="fixed">
      <Real unit="N.m/rad" start="0" min="0" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="activeReturnSpeed" valueReference="20" description="u_r: speed from which the active return acts in full (linear from standstill)" causality="parameter" variability="fixed">
      <Real unit="m/s" displayUnit="km/h" start="5" min="0.001" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="assistGearRatio" valueReference="21" description="Na: assist motor to pinion ratio (EpsPlant's)" causality="parameter" variability="fixed">
      <Real start="15.93369" min="0.1" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="assistMotorTorqueConstant" valueReference="22" description="kt,a of the assist motor (EpsPlant's)" causality="parameter" variability="fixed">
      <Real unit="N.m/A" start="0.05" min="0.000001" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="currentLimit" valueReference="23" description="|ia| limit (the rig's AssistCurrentCommand range is ±30 A)" causality="parameter" variability="fixed">
      <Real unit="A" start="30" min="0.001" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="currentRateLimit" valueReference="24" description="|dia/dt| limit" causality="parameter" variability="fixed">
      <Real unit="A/s" start="20000" min="0.001" max="1000000000"/>
    </ScalarVariable>
    <ScalarVariable name="assistFadeTime" valueReference="25" description="Time of the fade in or out (smoothstep); 0: immediate" causality="parameter" variability="fixed">
      <Real unit="s" start="0.5" min="0" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="controllerStep" valueReference="26" description="Sample period of the controller" causality="parameter" variability="fixed">
      <Real unit="s" displayUnit="ms" start="0.001" min="0.00001" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="torsionBarTorqueEstimated" valueReference="27" description="Virtual torque sensor Kc·(θ̂c − ûr/rp) (Observer), for torqueSource = torsionBarTorqueEstimate" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="8" dependencies="" dependenciesKind=""/>
      <Unknown index="9" dependencies="" dependenciesKind=""/>
      <Unknown index="10" dependencies="" dependenciesKind=""/>
      <Unknown index="11" dependencies="" dependenciesKind=""/>
      <Unknown index="12" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
