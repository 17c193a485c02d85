<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Driver" instantiationToken="{af9073cc-d22d-5f48-e5dc-cdff9f1ef8c6}" description="Driver model (Nehaoua et al. 2013, sections V-B, V-C): steering-wheel angle tracking by an arm impedance (parking manoeuvre)" generationTool="eps_testbed 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Driver" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canBeInstantiatedOnlyOncePerProcess="false" hasEventMode="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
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
    <EnumerationType name="DriverMode">
      <Item name="angleTracking" value="1" description="Track a steering-wheel angle reference with an arm impedance (parking manoeuvre)"/>
    </EnumerationType>
    <EnumerationType name="ReferenceProfile">
      <Item name="sine" value="1" description="θref = referenceAmplitude·sin(2π t / referencePeriod)"/>
      <Item name="table" value="2" description="θref interpolated linearly in the CSV file referenceTable (time [s], angle [rad])"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: a value clamped, a limit exceeded"/>
    <Category name="logStatusDiscard" description="A step or call whose result was discarded"/>
    <Category name="logStatusError" description="Errors: invalid arguments, calls in the wrong state, invalid parameters"/>
    <Category name="logStatusFatal" description="Fatal errors: internal failures"/>
    <Category name="logEvents" description="Information on state changes of the instance"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="12" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="steeringWheelAngle" valueReference="1" description="True steering-wheel angle θc (the wheel the driver holds)" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0"/>
    <Float64 name="steeringWheelSpeed" valueReference="2" description="True steering-wheel speed θ̇c" causality="input" variability="continuous" unit="rad/s" displayUnit="deg/s" start="0"/>
    <Float64 name="driverTorque" valueReference="3" description="Driver torque Td on the steering wheel" causality="output" variability="continuous" unit="N.m"/>
    <Float64 name="steeringWheelAngleReference" valueReference="4" description="The angle the driver aims at, θref" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="steeringWheelSpeedReference" valueReference="5" description="Its rate θ̇ref" causality="output" variability="continuous" unit="rad/s" displayUnit="deg/s"/>
    <Enumeration name="driverMode" valueReference="6" description="What the driver does" causality="parameter" variability="fixed" declaredType="DriverMode" start="1"/>
    <Enumeration name="referenceProfile" valueReference="7" description="Where the angle reference comes from" causality="parameter" variability="fixed" declaredType="ReferenceProfile" start="1"/>
    <Float64 name="referenceAmplitude" valueReference="8" description="Amplitude of the sine reference (default 1.5 turns)" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" start="9.42477796076938" min="0" max="50"/>
    <Float64 name="referencePeriod" valueReference="9" description="Period of the sine reference" causality="parameter" variability="fixed" unit="s" start="12" min="0.001" max="10000"/>
    <String name="referenceTable" valueReference="10" description="CSV file of the table reference: rows 'time, angle' in s and rad, times increasing; relative to the FMU's resources folder, or absolute" causality="parameter" variability="fixed">
      <Start value=""/>
    </String>
    <Float64 name="armStiffness" valueReference="11" description="Arm stiffness K of the angle-tracking impedance" causality="parameter" variability="fixed" unit="N.m/rad" start="300" min="0" max="100000"/>
    <Float64 name="armDamping" valueReference="12" description="Arm damping B of the angle-tracking impedance (B·T/Jc &lt; 2 for a driver sampled every T)" causality="parameter" variability="fixed" unit="N.m.s/rad" start="4" min="0" max="1000"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="1 2" dependenciesKind="dependent dependent"/>
    <Output valueReference="4" dependencies="" dependenciesKind=""/>
    <Output valueReference="5" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
  </ModelStructure>
</fmiModelDescription>
