<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="HardwareAdapter" instantiationToken="{1aa665df-70d4-9df1-8268-25f0e5adf78c}" description="Hardware adapter (Nehaoua et al. 2013, section II, low-level management): the rig's CAN frames (DBC), simulated in-process or over UDP (cannelloni) or SocketCAN, with watchdog" generationTool="eps_testbed 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="HardwareAdapter" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canBeInstantiatedOnlyOncePerProcess="false" hasEventMode="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false" maxOutputDerivativeOrder="0"/>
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
    <EnumerationType name="Backend">
      <Item name="simulated" value="1" description="In-process rig between the controllers and EpsPlant: current loops, encoders, torque sensor, noise, delay; values through the DBC frames' signals"/>
      <Item name="udp" value="2" description="The physical rig (or rig-emulator) over UDP in the cannelloni format, lockstep"/>
      <Item name="socketcan" value="3" description="The physical rig on a SocketCAN interface, lockstep"/>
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
    <Float64 name="loadCurrentReference" valueReference="1" description="Load-motor current reference (LoadController); positive pushes the rack towards +rackPosition" causality="input" variability="continuous" unit="A" start="0" min="-1000" max="1000"/>
    <Float64 name="assistCurrentReference" valueReference="2" description="Assist-motor current reference (assist law)" causality="input" variability="continuous" unit="A" start="0" min="-1000" max="1000"/>
    <Float64 name="steeringWheelAngle" valueReference="3" description="EpsPlant's column angle θc, seen by the column encoder (simulated backend)" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0" min="-10000" max="10000"/>
    <Float64 name="loadMotorAngle" valueReference="4" description="EpsPlant's load-motor angle θl, seen by the load-motor encoder (simulated backend)" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0" min="-1000000" max="1000000"/>
    <Float64 name="torsionBarTorque" valueReference="5" description="EpsPlant's torsion-bar torque Tcc, seen by the torque sensor (simulated backend)" causality="input" variability="continuous" unit="N.m" start="0" min="-10000" max="10000"/>
    <Float64 name="loadCurrent" valueReference="6" description="Load-motor current: applied to EpsPlant during the coming period (simulated), the current the rig's drive measured (udp, socketcan)" causality="output" variability="continuous" unit="A"/>
    <Float64 name="assistCurrent" valueReference="7" description="Assist-motor current: applied to EpsPlant during the coming period (simulated), the current the rig's drive measured (udp, socketcan)" causality="output" variability="continuous" unit="A"/>
    <Float64 name="steeringWheelAngleMeasured" valueReference="8" description="Column angle from the column encoder, 2π·count/N" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="steeringWheelSpeedMeasured" valueReference="9" description="Column speed from the difference of consecutive encoder readings" causality="output" variability="continuous" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="rackPositionMeasured" valueReference="10" description="Rack position from the load-motor encoder, (count/N)·screwLead/beltRatio" causality="output" variability="continuous" unit="m" displayUnit="mm"/>
    <Float64 name="rackSpeedMeasured" valueReference="11" description="Rack speed from the difference of consecutive encoder readings" causality="output" variability="continuous" unit="m/s" displayUnit="mm/s"/>
    <Float64 name="torsionBarTorqueMeasured" valueReference="12" description="Torque-sensor reading (0.01 N·m resolution)" causality="output" variability="continuous" unit="N.m"/>
    <Float64 name="loadCurrentMeasured" valueReference="13" description="Load-motor current the drive measures (1 mA resolution), that of the last period" causality="output" variability="continuous" unit="A"/>
    <Float64 name="assistCurrentMeasured" valueReference="14" description="Assist-motor current the drive measures (1 mA resolution), that of the last period" causality="output" variability="continuous" unit="A"/>
    <Int32 name="framesRejected" valueReference="15" description="Frames and datagrams refused so far (wrong checksum, length, counter, id, source, version, count; truncated or oversized)" causality="output" variability="discrete"/>
    <Boolean name="rigFault" valueReference="16" description="The rig's Fault bit in its last answer" causality="output" variability="discrete"/>
    <Float64 name="pacingJitter" valueReference="17" description="With realTimePacing: the largest lateness of a period's end behind its wall-clock deadline so far" causality="output" variability="continuous" unit="s" displayUnit="ms"/>
    <Enumeration name="backend" valueReference="18" description="Where the rig is: simulated in-process, or the physical rig over UDP (cannelloni) or SocketCAN" causality="parameter" variability="fixed" declaredType="Backend" start="1"/>
    <Float64 name="adapterStep" valueReference="19" description="Adapter period: one command and one answer per period (paper: 1 ms)" causality="parameter" variability="fixed" unit="s" displayUnit="ms" start="0.001" min="0.00001" max="1"/>
    <String name="dbcFile" valueReference="20" description="DBC file of the rig's frames, relative to the FMU's resources folder, or absolute" causality="parameter" variability="fixed">
      <Start value="rig/eps_rig.dbc"/>
    </String>
    <String name="udpRemote" valueReference="21" description="udp backend: the rig's (cannelloni gateway's) address; datagrams from any other source are dropped" causality="parameter" variability="fixed">
      <Start value="127.0.0.1:20000"/>
    </String>
    <String name="udpLocal" valueReference="22" description="udp backend: the adapter's own address" causality="parameter" variability="fixed">
      <Start value="127.0.0.1:20001"/>
    </String>
    <String name="canInterface" valueReference="23" description="socketcan backend: the CAN interface" causality="parameter" variability="fixed">
      <Start value="can0"/>
    </String>
    <Boolean name="realTimePacing" valueReference="24" description="udp/socketcan: doStep returns no earlier than each period's wall-clock deadline, holding the last answer when one is late" causality="parameter" variability="fixed" start="false"/>
    <Float64 name="watchdogTimeout" valueReference="25" description="udp/socketcan: longest wait for a valid answer before doStep returns Error and the rig is disabled" causality="parameter" variability="fixed" unit="s" displayUnit="ms" start="0.02" min="0.0001" max="10"/>
    <Boolean name="stopOnRigFault" valueReference="26" description="Handle the rig's Fault bit like the watchdog: disable the rig and return Error" causality="parameter" variability="fixed" start="true"/>
    <Boolean name="quantization" valueReference="27" description="simulated: round to whole encoder counts and to the frames' resolutions (false: exact values)" causality="parameter" variability="fixed" start="true"/>
    <Int32 name="encoderCountsPerRevolution" valueReference="28" description="Counts per revolution N of both encoders" causality="parameter" variability="fixed" start="4096" min="1" max="4194304"/>
    <Float64 name="beltRatio" valueReference="29" description="Belt reduction ratio Nl (θl = Nl θs)" causality="parameter" variability="fixed" start="3" min="0.1" max="100"/>
    <Float64 name="screwLead" valueReference="30" description="Ball-screw lead p" causality="parameter" variability="fixed" unit="m/rev" displayUnit="mm/rev" start="0.005" min="0.0001" max="0.1"/>
    <Float64 name="currentLoopBandwidth" valueReference="31" description="simulated: bandwidth fc of each drive's current loop (first-order lag)" causality="parameter" variability="fixed" unit="Hz" start="1000" min="1" max="10000000"/>
    <Float64 name="currentLimit" valueReference="32" description="simulated: |current| limit of each drive" causality="parameter" variability="fixed" unit="A" start="30" min="0" max="1000"/>
    <Float64 name="angleNoise" valueReference="33" description="simulated: standard deviation of white noise on both encoder angles (before quantisation)" causality="parameter" variability="fixed" unit="rad" start="0" min="0" max="1"/>
    <Float64 name="torqueNoise" valueReference="34" description="simulated: standard deviation of white noise on the torque sensor" causality="parameter" variability="fixed" unit="N.m" start="0" min="0" max="100"/>
    <Float64 name="currentNoise" valueReference="35" description="simulated: standard deviation of white noise on the measured currents" causality="parameter" variability="fixed" unit="A" start="0" min="0" max="10"/>
    <Int32 name="noiseSeed" valueReference="36" description="simulated: seed of the noise generator (the same seed gives the same run)" causality="parameter" variability="fixed" start="1" min="0" max="2147483647"/>
    <Int32 name="transportDelay" valueReference="37" description="simulated: delay of the sensor signals in adapter periods" causality="parameter" variability="fixed" start="0" min="0" max="64"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="6" dependencies="1" dependenciesKind="dependent"/>
    <Output valueReference="7" dependencies="2" dependenciesKind="dependent"/>
    <Output valueReference="8" dependencies="3" dependenciesKind="dependent"/>
    <Output valueReference="9" dependencies="3" dependenciesKind="dependent"/>
    <Output valueReference="10" dependencies="4" dependenciesKind="dependent"/>
    <Output valueReference="11" dependencies="4" dependenciesKind="dependent"/>
    <Output valueReference="12" dependencies="5" dependenciesKind="dependent"/>
    <Output valueReference="13" dependencies="" dependenciesKind=""/>
    <Output valueReference="14" dependencies="" dependenciesKind=""/>
    <Output valueReference="15" dependencies="" dependenciesKind=""/>
    <Output valueReference="16" dependencies="" dependenciesKind=""/>
    <Output valueReference="17" dependencies="" dependenciesKind=""/>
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
  </ModelStructure>
</fmiModelDescription>
