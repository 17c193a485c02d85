<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Driver" guid="{0d2ed870-767f-9be0-065b-8a73d23afd7e}" description="Driver model (Nehaoua et al. 2013, sections V-B, V-C): steering-wheel angle tracking by an arm impedance (parking manoeuvre)" generationTool="eps_testbed 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Driver" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <SimpleType name="DriverMode">
      <Enumeration>
        <Item name="angleTracking" value="1" description="Track a steering-wheel angle reference with an arm impedance (parking manoeuvre)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ReferenceProfile">
      <Enumeration>
        <Item name="sine" value="1" description="θref = referenceAmplitude·sin(2π t / referencePeriod)"/>
        <Item name="table" value="2" description="θref interpolated linearly in the CSV file referenceTable (time [s], angle [rad])"/>
      </Enumeration>
    </SimpleType>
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
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelAngle" valueReference="1" description="True steering-wheel angle θc (the wheel the driver holds)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelSpeed" valueReference="2" description="True steering-wheel speed θ̇c" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="driverTorque" valueReference="3" description="Driver torque Td on the steering wheel" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelAngleReference" valueReference="4" description="The angle the driver aims at, θref" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelSpeedReference" valueReference="5" description="Its rate θ̇ref" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="driverMode" valueReference="6" description="What the driver does" causality="parameter" variability="fixed">
      <Enumeration declaredType="DriverMode" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="referenceProfile" valueReference="7" description="Where the angle reference comes from" causality="parameter" variability="fixed">
      <Enumeration declaredType="ReferenceProfile" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="referenceAmplitude" valueReference="8" description="Amplitude of the sine reference (default 1.5 turns)" causality="parameter" variability="fixed">
      <Real unit="rad" displayUnit="deg" start="9.42477796076938" min="0" max="50"/>
    </ScalarVariable>
    <ScalarVariable name="referencePeriod" valueReference="9" description="Period of the sine reference" causality="parameter" variability="fixed">
      <Real unit="s" start="12" min="0.001" max="10000"/>
    </ScalarVariable>
    <ScalarVariable name="referenceTable" valueReference="10" description="CSV file of the table reference: rows 'time, angle' in s and rad, times increasing; relative to the FMU's resources folder, or absolute" causality="parameter" variability="fixed">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="armStiffness" valueReference="11" description="Arm stiffness K of the angle-tracking impedance" causality="parameter" variability="fixed">
      <Real unit="N.m/rad" start="300" min="0" max="100000"/>
    </ScalarVariable>
    <ScalarVariable name="armDamping" valueReference="12" description="Arm damping B of the angle-tracking impedance (B·T/Jc &lt; 2 for a driver sampled every T)" causality="parameter" variability="fixed">
      <Real unit="N.m.s/rad" start="4" min="0" max="1000"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="2 3" dependenciesKind="dependent dependent"/>
      <Unknown index="5" dependencies="" dependenciesKind=""/>
      <Unknown index="6" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
