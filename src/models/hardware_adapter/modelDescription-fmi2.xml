<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="HardwareAdapter" guid="{0bd74d9c-2a20-2b89-7717-b8f2dc5098f7}" description="Hardware adapter (Nehaoua et al. 2013, section II, low-level management): the rig's CAN frames (DBC), simulated in-process or over UDP (cannelloni) or SocketCAN, with watchdog" generationTool="eps_testbed 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="HardwareAdapter" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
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
    <SimpleType name="Backend" description="1 = simulated: In-process rig between the controllers and EpsPlant: current loops, encoders, torque sensor, noise, delay; values through the DBC frames' signals; 2 = udp: The physical rig (or rig-emulator) over UDP in the cannelloni format, lockstep; 3 = socketcan: The physical rig on a SocketCAN interface, lockstep">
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
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="loadCurrentReference" valueReference="1" description="Load-motor current reference (LoadController); positive pushes the rack towards +rackPosition" causality="input" variability="continuous">
      <Real unit="A" start="0" min="-1000" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="assistCurrentReference" valueReference="2" description="Assist-motor current reference (assist law)" causality="input" variability="continuous">
      <Real unit="A" start="0" min="-1000" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelAngle" valueReference="3" description="EpsPlant's column angle θc, seen by the column encoder (simulated backend)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0" min="-10000" max="10000"/>
    </ScalarVariable>
    <ScalarVariable name="loadMotorAngle" valueReference="4" description="EpsPlant's load-motor angle θl, seen by the load-motor encoder (simulated backend)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0" min="-1000000" max="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="torsionBarTorque" valueReference="5" description="EpsPlant's torsion-bar torque Tcc, seen by the torque sensor (simulated backend)" causality="input" variability="continuous">
      <Real unit="N.m" start="0" min="-10000" max="10000"/>
    </ScalarVariable>
    <ScalarVariable name="loadCurrent" valueReference="6" description="Load-motor current: applied to EpsPlant during the coming period (simulated), the current the rig's drive measured (udp, socketcan)" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="assistCurrent" valueReference="7" description="Assist-motor current: applied to EpsPlant during the coming period (simulated), the current the rig's drive measured (udp, socketcan)" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelAngleMeasured" valueReference="8" description="Column angle from the column encoder, 2π·count/N" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelSpeedMeasured" valueReference="9" description="Column speed from the difference of consecutive encoder readings" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="rackPositionMeasured" valueReference="10" description="Rack position from the load-motor encoder, (count/N)·screwLead/beltRatio" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="rackSpeedMeasured" valueReference="11" description="Rack speed from the difference of consecutive encoder readings" causality="output" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="torsionBarTorqueMeasured" valueReference="12" description="Torque-sensor reading (0.01 N·m resolution)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="loadCurrentMeasured" valueReference="13" description="Load-motor current the drive measures (1 mA resolution), that of the last period" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="assistCurrentMeasured" valueReference="14" description="Assist-motor current the drive measures (1 mA resolution), that of the last period" causality="output" variability="continuous">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="framesRejected" valueReference="15" description="Frames and datagrams refused so far (wrong checksum, length, counter, id, source, version, count; truncated or oversized)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="rigFault" valueReference="16" description="The rig's Fault bit in its last answer" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="pacingJitter" valueReference="17" description="With realTimePacing: the largest lateness of a period's end behind its wall-clock deadline so far" causality="output" variability="continuous">
      <Real unit="s" displayUnit="ms"/>
    </ScalarVariable>
    <ScalarVariable name="backend" valueReference="18" description="Where the rig is: simulated in-process, or the physical rig over UDP (cannelloni) or SocketCAN" causality="parameter" variability="fixed">
      <Integer declaredType="Backend" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="adapterStep" valueReference="19" description="Adapter period: one command and one answer per period (paper: 1 ms)" causality="parameter" variability="fixed">
      <Real unit="s" displayUnit="ms" start="0.001" min="0.00001" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="dbcFile" valueReference="20" description="DBC file of the rig's frames, relative to the FMU's resources folder, or absolute" causality="parameter" variability="fixed">
      <String start="rig/eps_rig.dbc"/>
    </ScalarVariable>
    <ScalarVariable name="udpRemote" valueReference="21" description="udp backend: the rig's (cannelloni gateway's) address; datagrams from any other source are dropped" causality="parameter" variability="fixed">
      <String start="127.0.0.1:20000"/>
    </ScalarVariable>
    <ScalarVariable name="udpLocal" valueReference="22" description="udp backend: the adapter's own address" causality="parameter" variability="fixed">
      <String start="127.0.0.1:20001"/>
    </ScalarVariable>
    <ScalarVariable name="canInterface" valueReference="23" description="socketcan backend: the CAN interface" causality="parameter" variability="fixed">
      <String start="can0"/>
    </ScalarVariable>
    <ScalarVariable name="realTimePacing" valueReference="24" description="udp/socketcan: doStep returns no earlier than each period's wall-clock deadline, holding the last answer when one is late" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="watchdogTimeout" valueReference="25" description="udp/socketcan: longest wait for a valid answer before doStep returns Error and the rig is disabled" causality="parameter" variability="fixed">
      <Real unit="s" displayUnit="ms" start="0.02" min="0.0001" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="stopOnRigFault" valueReference="26" description="Handle the rig's Fault bit like the watchdog: disable the rig and return Error" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="quantization" valueReference="27" description="simulated: round to whole encoder counts and to the frames' resolutions (false: exact values)" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="encoderCountsPerRevolution" valueReference="28" description="Counts per revolution N of both encoders" causality="parameter" variability="fixed">
      <Integer start="4096" min="1" max="4194304"/>
    </ScalarVariable>
    <ScalarVariable name="beltRatio" valueReference="29" description="Belt reduction ratio Nl (θl = Nl θs)" causality="parameter" variability="fixed">
      <Real start="3" min="0.1" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="screwLead" valueReference="30" description="Ball-screw lead p" causality="parameter" variability="fixed">
      <Real unit="m/rev" displayUnit="mm/rev" start="0.005" min="0.0001" max="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="currentLoopBandwidth" valueReference="31" description="simulated: bandwidth fc of each drive's current loop (first-order lag)" causality="parameter" variability="fixed">
      <Real unit="Hz" start="1000" min="1" max="10000000"/>
    </ScalarVariable>
    <ScalarVariable name="currentLimit" valueReference="32" description="simulated: |current| limit of each drive" causality="parameter" variability="fixed">
      <Real unit="A" start="30" min="0" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="angleNoise" valueReference="33" description="simulated: standard deviation of white noise on both encoder angles (before quantisation)" causality="parameter" variability="fixed">
      <Real unit="rad" start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="torqueNoise" valueReference="34" description="simulated: standard deviation of white noise on the torque sensor" causality="parameter" variability="fixed">
      <Real unit="N.m" start="0" min="0" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="currentNoise" valueReference="35" description="simulated: standard deviation of white noise on the measured currents" causality="parameter" variability="fixed">
      <Real unit="A" start="0" min="0" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="noiseSeed" valueReference="36" description="simulated: seed of the noise generator (the same seed gives the same run)" causality="parameter" variability="fixed">
      <Integer start="1" min="0" max="2147483647"/>
    </ScalarVariable>
    <ScalarVariable name="transportDelay" valueReference="37" description="simulated: delay of the sensor signals in adapter periods" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="64"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies="2" dependenciesKind="dependent"/>
      <Unknown index="8" dependencies="3" dependenciesKind="dependent"/>
      <Unknown index="9" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="10" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="11" dependencies="5" dependenciesKind="dependent"/>
      <Unknown index="12" dependencies="5" dependenciesKind="dependent"/>
      <Unknown index="13" dependencies="6" dependenciesKind="dependent"/>
      <Unknown index="14" dependencies="" dependenciesKind=""/>
      <Unknown index="15" dependencies="" dependenciesKind=""/>
      <Unknown index="16" dependencies="" dependenciesKind=""/>
      <Unknown index="17" dependencies="" dependenciesKind=""/>
      <Unknown index="18" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
