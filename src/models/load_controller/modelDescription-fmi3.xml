<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="LoadController" instantiationToken="{cd94de45-9e8f-e0cc-e2f8-711c5bc7e846}" description="Load rack-force controller (Nehaoua et al. 2013, section V-A): PI on the reference minus the estimated rack force with feed-forward, current limit and anti-windup" generationTool="eps_testbed 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="LoadController" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canBeInstantiatedOnlyOncePerProcess="false" hasEventMode="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false" maxOutputDerivativeOrder="0"/>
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
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/A">
      <BaseUnit kg="1" m="1" s="-2" A="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000" offset="0"/>
      <DisplayUnit name="km/h" factor="3.6" offset="0"/>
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
  <DefaultExperiment startTime="0" stopTime="12" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="rackForceReference" valueReference="1" description="Reference rack force Fr,ref (FrontAssembly), positive resisting +rackPosition" causality="input" variability="continuous" unit="N" displayUnit="kN" start="0"/>
    <Float64 name="rackForceEstimated" valueReference="2" description="Estimated rack force F̂r (Observer)" causality="input" variability="continuous" unit="N" displayUnit="kN" start="0"/>
    <Float64 name="loadCurrentReference" valueReference="3" description="Load-motor current reference il" causality="output" variability="continuous" unit="A"/>
    <Float64 name="forceError" valueReference="4" description="Rack force error Fr,ref − F̂r at the last sample" causality="output" variability="continuous" unit="N"/>
    <Boolean name="currentSaturated" valueReference="5" description="True while the current reference is at its limit" causality="output" variability="discrete"/>
    <Float64 name="loadForceGain" valueReference="6" description="Quasi-static rack force per load current G = dFr/dil (EpsPlant's loadForceGain: −2πη·Nl·kt,l/p)" causality="parameter" variability="fixed" unit="N/A" start="-2714.336" min="-1000000" max="1000000"/>
    <Float64 name="proportionalGain" valueReference="7" description="Kp of the PI on the force error (the loop closes through the observer's estimate, which limits its bandwidth)" causality="parameter" variability="fixed" start="0.1" min="0" max="1000"/>
    <Float64 name="integralGain" valueReference="8" description="Ki of the PI on the force error" causality="parameter" variability="fixed" unit="1/s" start="2" min="0" max="100000"/>
    <Float64 name="currentLimit" valueReference="9" description="|il| limit of the load motor's current" causality="parameter" variability="fixed" unit="A" start="10" min="0.001" max="1000"/>
    <Float64 name="controllerStep" valueReference="10" description="Sample period of the controller (paper: 1 ms)" causality="parameter" variability="fixed" unit="s" displayUnit="ms" start="0.001" min="0.00001" max="1"/>
    <Float64 name="rackSpeedEstimated" valueReference="11" description="Estimated rack speed v̂r (Observer), for the load-side compensation" causality="input" variability="continuous" unit="m/s" start="0"/>
    <Float64 name="inertiaCompensation" valueReference="12" description="m̂l: load-side inertia at the rack taken out of the force, (2π/p)²·η·(Js + Nl²·Jl) for all of it (EpsPlant's loadSideMass); 0: none" causality="parameter" variability="fixed" unit="kg" start="0" min="0" max="100000"/>
    <Float64 name="dampingCompensation" valueReference="13" description="b̂l: load-side damping at the rack taken out of the force, (2π/p)²·η·(βs + Nl²·βl) for all of it (EpsPlant's loadSideDamping); 0: none" causality="parameter" variability="fixed" unit="N.s/m" start="0" min="0" max="1000000"/>
    <Float64 name="accelerationFilterTime" valueReference="14" description="Time constant of the first-order filter on the difference of rackSpeedEstimated that gives âr" causality="parameter" variability="fixed" unit="s" displayUnit="ms" start="0.02" min="0.0001" max="10"/>
    <Float64 name="estimateFadeIn" valueReference="15" description="The terms that use the observer's estimates (the PI's error, the compensation) are faded in over this time from the start (smoothstep), so that the observer's start-up transient does not drive the load motor; 0: from the first sample" causality="parameter" variability="fixed" unit="s" start="0" min="0" max="100"/>
    <Float64 name="compensationForce" valueReference="16" description="m̂l·âr + b̂l·v̂r at the last sample (subtracted from the feed-forward)" causality="output" variability="continuous" unit="N"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="" dependenciesKind=""/>
    <Output valueReference="4" dependencies="" dependenciesKind=""/>
    <Output valueReference="5" dependencies="" dependenciesKind=""/>
    <Output valueReference="16" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="16"/>
  </ModelStructure>
</fmiModelDescription>
