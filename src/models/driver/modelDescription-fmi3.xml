<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Driver" instantiationToken="{696a3f18-bf2d-ebb2-ebb4-33969b48f8eb}" description="Driver model (Nehaoua et al. 2013, sections V-B, V-C): steering-wheel angle tracking by an arm impedance (parking manoeuvre), path following by a two-point visual driver (cornering), or by a preview path controller and a neuromuscular arm (any assistance law)" generationTool="eps_testbed 0.1.0" variableNamingConvention="flat">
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
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232" offset="0"/>
    </Unit>
    <Unit name="rad.s2/m">
      <BaseUnit m="-1" s="2" rad="1"/>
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
      <Item name="pathFollowing" value="2" description="Follow the track of trackFile with the two-point visual driver (cornering manoeuvre)"/>
      <Item name="pathFollowingNeuromuscular" value="3" description="Follow the track of trackFile with a preview path controller giving a steering-wheel angle demand to a neuromuscular arm (the same parameters under any assistance law)"/>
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
    <Float64 name="steeringWheelAngleReference" valueReference="4" description="The angle the driver aims at, θref (pathFollowingNeuromuscular: the angle demand θdem of its path controller)" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="steeringWheelSpeedReference" valueReference="5" description="Its rate θ̇ref (pathFollowingNeuromuscular: over the last arm sample)" causality="output" variability="continuous" unit="rad/s" displayUnit="deg/s"/>
    <Enumeration name="driverMode" valueReference="6" description="What the driver does" causality="parameter" variability="fixed" declaredType="DriverMode" start="1"/>
    <Enumeration name="referenceProfile" valueReference="7" description="Where the angle reference comes from" causality="parameter" variability="fixed" declaredType="ReferenceProfile" start="1"/>
    <Float64 name="referenceAmplitude" valueReference="8" description="Amplitude of the sine reference (default 1.5 turns)" causality="parameter" variability="fixed" unit="rad" displayUnit="deg" start="9.42477796076938" min="0" max="50"/>
    <Float64 name="referencePeriod" valueReference="9" description="Period of the sine reference" causality="parameter" variability="fixed" unit="s" start="12" min="0.001" max="10000"/>
    <String name="referenceTable" valueReference="10" description="CSV file of the table reference: rows 'time, angle' in s and rad, times increasing; relative to the FMU's resources folder, or absolute" causality="parameter" variability="fixed">
      <Start value=""/>
    </String>
    <Float64 name="armStiffness" valueReference="11" description="Arm stiffness K of the angle-tracking impedance" causality="parameter" variability="fixed" unit="N.m/rad" start="300" min="0" max="100000"/>
    <Float64 name="armDamping" valueReference="12" description="Arm damping B of the angle-tracking impedance (B·T/Jc &lt; 2 for a driver sampled every T)" causality="parameter" variability="fixed" unit="N.m.s/rad" start="4" min="0" max="1000"/>
    <String name="trackFile" valueReference="13" description="path following (both modes): CSV of the track, rows 'arcLength, curvature, speed' (m, 1/m, m/s; +curvature = left), starting at the origin heading +X; relative to the FMU's resources folder, or absolute" causality="parameter" variability="fixed">
      <Start value="tracks/synthetic_track.csv"/>
    </String>
    <Float64 name="farGain" valueReference="14" description="pathFollowing: Ka, gain on the far-point angle" causality="parameter" variability="fixed" unit="N.m/rad" start="90" min="0" max="10000"/>
    <Float64 name="nearGain" valueReference="15" description="pathFollowing: Kc, gain on the near-point angle" causality="parameter" variability="fixed" unit="N.m/rad" start="30" min="0" max="10000"/>
    <Float64 name="leadTime" valueReference="16" description="pathFollowing: TL, lead of the near-angle compensation" causality="parameter" variability="fixed" unit="s" start="0.6" min="0" max="100"/>
    <Float64 name="lagTime" valueReference="17" description="pathFollowing: TI, lag of the near-angle compensation" causality="parameter" variability="fixed" unit="s" start="0.2" min="0" max="100"/>
    <Float64 name="reactionDelay" valueReference="18" description="path following (both modes): τ, visual reaction delay (whole driverStep samples)" causality="parameter" variability="fixed" unit="s" start="0.12" min="0" max="2"/>
    <Float64 name="neuromuscularLag" valueReference="19" description="pathFollowing: TN, time constant of the arm's neuromuscular lag" causality="parameter" variability="fixed" unit="s" start="0.11" min="0" max="10"/>
    <Float64 name="kinestheticGain" valueReference="20" description="pathFollowing: KD, feedback of the steering-wheel angle" causality="parameter" variability="fixed" unit="N.m/rad" start="5" min="0" max="10000"/>
    <Float64 name="nearPointDistance" valueReference="21" description="pathFollowing: l_s, distance of the near point" causality="parameter" variability="fixed" unit="m" start="5" min="0.1" max="100"/>
    <Float64 name="farPointTime" valueReference="22" description="pathFollowing: T_f, preview time of the far point (distance u·T_f/2)" causality="parameter" variability="fixed" unit="s" start="1" min="0" max="10"/>
    <Float64 name="driverStep" valueReference="23" description="path following (both modes): sample period of the driver (its eyes, in pathFollowingNeuromuscular) on its own grid" causality="parameter" variability="fixed" unit="s" displayUnit="ms" start="0.01" min="0.0001" max="1"/>
    <Float64 name="positionX" valueReference="24" description="path following (both modes): position X of the vehicle's centre of gravity, earth axes (Vehicle)" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="positionY" valueReference="25" description="path following (both modes): position Y of the vehicle's centre of gravity (Vehicle)" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="yawAngle" valueReference="26" description="path following (both modes): vehicle heading ψ (Vehicle)" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0"/>
    <Float64 name="longitudinalSpeed" valueReference="27" description="path following (both modes): vehicle longitudinal speed u (Vehicle)" causality="input" variability="continuous" unit="m/s" displayUnit="km/h" start="0"/>
    <Float64 name="longitudinalSpeedReference" valueReference="28" description="path following (both modes): the track's speed at the closest point (to Vehicle)" causality="output" variability="continuous" unit="m/s" displayUnit="km/h"/>
    <Float64 name="lateralError" valueReference="29" description="path following (both modes): distance of the vehicle from the centre line at the last sample, positive to the left" causality="output" variability="continuous" unit="m"/>
    <Float64 name="headingError" valueReference="30" description="path following (both modes): vehicle heading minus the track's at the last sample" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="trackDistance" valueReference="31" description="path following (both modes): arc length of the closest centre-line point at the last sample" causality="output" variability="continuous" unit="m"/>
    <Float64 name="previewNearTime" valueReference="32" description="pathFollowingNeuromuscular: preview time of the nearest preview point (distance u·t along the track)" causality="parameter" variability="fixed" unit="s" start="0.6" min="0.01" max="10"/>
    <Float64 name="previewFarTime" valueReference="33" description="pathFollowingNeuromuscular: preview time of the farthest preview point" causality="parameter" variability="fixed" unit="s" start="1.5" min="0.01" max="10"/>
    <Int32 name="previewPoints" valueReference="34" description="pathFollowingNeuromuscular: number of preview points, evenly spread in time from previewNearTime to previewFarTime" causality="parameter" variability="fixed" start="6" min="1" max="64"/>
    <Float64 name="steeringRatio" valueReference="35" description="pathFollowingNeuromuscular: the car as the driver knows it: steering-wheel angle per road-wheel angle i_s (the shipped FrontAssembly and EpsPlant: about 18.3 on centre)" causality="parameter" variability="fixed" start="18.3" min="1" max="100"/>
    <Float64 name="wheelbase" valueReference="36" description="pathFollowingNeuromuscular: wheelbase L of the car as the driver knows it (Vehicle's lf + lr)" causality="parameter" variability="fixed" unit="m" start="2.76" min="0.5" max="20"/>
    <Float64 name="understeerGradient" valueReference="37" description="pathFollowingNeuromuscular: understeer gradient K_us of the car as the driver knows it, δ = (L + K_us·u²)·κ (docs/sources.md §7.3)" causality="parameter" variability="fixed" unit="rad.s2/m" start="0.0025" min="-0.1" max="0.1"/>
    <Float64 name="muscleStiffness" valueReference="38" description="pathFollowingNeuromuscular: intrinsic arm stiffness Km at the wheel, raised by co-contraction (typical: a few N·m/rad relaxed to tens co-contracted; Pick and Cole 2006, 2008)" causality="parameter" variability="fixed" unit="N.m/rad" start="60" min="0" max="10000"/>
    <Float64 name="reflexStiffness" valueReference="39" description="pathFollowingNeuromuscular: stretch-reflex gain Kr on the arm's angle error (of the order of the intrinsic stiffness: a large reflex gain destabilises; Pick and Cole 2008, Hoult and Cole 2008)" causality="parameter" variability="fixed" unit="N.m/rad" start="40" min="0" max="10000"/>
    <Float64 name="reflexDelay" valueReference="40" description="pathFollowingNeuromuscular: stretch-reflex delay τr (spinal reflex: 30-50 ms), whole armStep samples" causality="parameter" variability="fixed" unit="s" displayUnit="ms" start="0.04" min="0" max="0.5"/>
    <Float64 name="muscleActivationTime" valueReference="41" description="pathFollowingNeuromuscular: time constant Tact of the reflex's muscle activation (typical 20-40 ms); 0: none" causality="parameter" variability="fixed" unit="s" displayUnit="ms" start="0.03" min="0" max="1"/>
    <Float64 name="armInertia" valueReference="42" description="pathFollowingNeuromuscular: inertia Ja of the arms and hands about the column (typical 0.05-0.15 kg·m²; Pick and Cole 2006)" causality="parameter" variability="fixed" unit="kg.m2" start="0.1" min="0.001" max="10"/>
    <Float64 name="armViscousDamping" valueReference="43" description="pathFollowingNeuromuscular: viscous damping Ba of the arms (typical 0.5-3 N·m·s/rad; Pick and Cole 2006)" causality="parameter" variability="fixed" unit="N.m.s/rad" start="3" min="0" max="1000"/>
    <Float64 name="gripStiffness" valueReference="44" description="pathFollowingNeuromuscular: stiffness Kg of the hands' grip on the wheel (tissue compliance; with the arm's inertia on the column the grip mode is about 16 Hz, above the driver's band)" causality="parameter" variability="fixed" unit="N.m/rad" start="300" min="1" max="100000"/>
    <Float64 name="gripDamping" valueReference="45" description="pathFollowingNeuromuscular: damping Bg of the grip (Bg·T/Jc &lt; 2 for a driver sampled every T, as armDamping)" causality="parameter" variability="fixed" unit="N.m.s/rad" start="3" min="0" max="1000"/>
    <Float64 name="armStep" valueReference="46" description="pathFollowingNeuromuscular: sample period of the arm, which holds the wheel: step the Driver at this rate (the plant's)" causality="parameter" variability="fixed" unit="s" displayUnit="ms" start="0.001" min="0.00001" max="0.1"/>
    <Float64 name="muscleTorqueLimit" valueReference="47" description="pathFollowingNeuromuscular: largest torque the arms' muscles produce at the wheel" causality="parameter" variability="fixed" unit="N.m" start="30" min="0" max="1000"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="1 2" dependenciesKind="dependent dependent"/>
    <Output valueReference="4" dependencies="" dependenciesKind=""/>
    <Output valueReference="5" dependencies="" dependenciesKind=""/>
    <Output valueReference="28" dependencies="" dependenciesKind=""/>
    <Output valueReference="29" dependencies="" dependenciesKind=""/>
    <Output valueReference="30" dependencies="" dependenciesKind=""/>
    <Output valueReference="31" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
  </ModelStructure>
</fmiModelDescription>
