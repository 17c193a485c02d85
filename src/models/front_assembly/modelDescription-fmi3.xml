<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="FrontAssembly" instantiationToken="{32939c4b-455f-d11f-7026-1cc2b3e8f31b}" description="Front assembly (Nehaoua et al. 2013, section III-B to D): McPherson steering kinematics of both front wheels, PAC2002 tyres, standstill torque with hysteresis, reference rack force by virtual power" generationTool="eps_testbed 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="FrontAssembly" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canBeInstantiatedOnlyOncePerProcess="false" hasEventMode="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="kN" factor="0.001" offset="0"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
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
    <Unit name="rad/m">
      <BaseUnit m="-1" rad="1"/>
      <DisplayUnit name="deg/mm" factor="5.7295779513082325e-2" offset="0"/>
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
  <DefaultExperiment startTime="0" stopTime="12" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="rackPosition" valueReference="1" description="Rack position ur, positive towards the vehicle's left (steers right)" causality="input" variability="continuous" unit="m" displayUnit="mm" start="0"/>
    <Float64 name="rackSpeed" valueReference="2" description="Rack speed dur/dt (rack friction)" causality="input" variability="continuous" unit="m/s" displayUnit="mm/s" start="0"/>
    <Float64 name="longitudinalSpeed" valueReference="3" description="Vehicle longitudinal speed u at the centre of gravity, body axes" causality="input" variability="continuous" unit="m/s" displayUnit="km/h" start="0"/>
    <Float64 name="lateralSpeed" valueReference="4" description="Vehicle lateral speed v at the centre of gravity, body axes (positive to the left)" causality="input" variability="continuous" unit="m/s" start="0"/>
    <Float64 name="yawRate" valueReference="5" description="Vehicle yaw rate r (positive turning left)" causality="input" variability="continuous" unit="rad/s" displayUnit="deg/s" start="0"/>
    <Float64 name="wheelLoadFrontLeft" valueReference="6" description="Vertical load Fz of the front-left tyre (road on tyre, positive up)" causality="input" variability="continuous" unit="N" displayUnit="kN" start="4000"/>
    <Float64 name="wheelLoadFrontRight" valueReference="7" description="Vertical load Fz of the front-right tyre" causality="input" variability="continuous" unit="N" displayUnit="kN" start="4000"/>
    <Float64 name="roadFriction" valueReference="8" description="Road friction factor: scales the tyre's peak friction (LMUX, LMUY) and the standstill friction" causality="input" variability="continuous" start="1" min="0.05" max="2"/>
    <Float64 name="slipRatioFrontLeft" valueReference="9" description="Longitudinal slip ratio κ of the front-left tyre (0 = free rolling)" causality="input" variability="continuous" start="0" min="-1" max="1"/>
    <Float64 name="slipRatioFrontRight" valueReference="10" description="Longitudinal slip ratio κ of the front-right tyre" causality="input" variability="continuous" start="0" min="-1" max="1"/>
    <Float64 name="steerAngleFrontLeft" valueReference="11" description="Road-plane steer angle δe of the front-left wheel (positive = left)" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="steerAngleFrontRight" valueReference="12" description="Road-plane steer angle δe of the front-right wheel" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="camberFrontLeft" valueReference="13" description="Camber γ of the front-left wheel, positive = top leaning outboard" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="camberFrontRight" valueReference="14" description="Camber γ of the front-right wheel, positive = top leaning outboard" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="kingpinAngleFrontLeft" valueReference="15" description="Rotation δ of the front-left knuckle about its kingpin axis (positive = left)" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="kingpinAngleFrontRight" valueReference="16" description="Rotation δ of the front-right knuckle about its kingpin axis" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="steeringGearRatioFrontLeft" valueReference="17" description="∂δ/∂ur of the front-left wheel (eq 14)" causality="output" variability="continuous" unit="rad/m"/>
    <Float64 name="steeringGearRatioFrontRight" valueReference="18" description="∂δ/∂ur of the front-right wheel (eq 14)" causality="output" variability="continuous" unit="rad/m"/>
    <Float64 name="slipAngleFrontLeft" valueReference="19" description="Slip angle α of the front-left tyre (ISO: Fy &lt; 0 for α &gt; 0)" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="slipAngleFrontRight" valueReference="20" description="Slip angle α of the front-right tyre" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="tyreForceXFrontLeft" valueReference="21" description="Road-on-tyre force of the front-left wheel along the vehicle x axis (forward)" causality="output" variability="continuous" unit="N" displayUnit="kN"/>
    <Float64 name="tyreForceYFrontLeft" valueReference="22" description="Road-on-tyre force of the front-left wheel along the vehicle y axis (left)" causality="output" variability="continuous" unit="N" displayUnit="kN"/>
    <Float64 name="tyreMomentZFrontLeft" valueReference="23" description="Road-on-tyre moment of the front-left wheel about the vertical: aligning moment (rolling) and bore torque (standstill)" causality="output" variability="continuous" unit="N.m"/>
    <Float64 name="tyreForceXFrontRight" valueReference="24" description="Road-on-tyre force of the front-right wheel along the vehicle x axis" causality="output" variability="continuous" unit="N" displayUnit="kN"/>
    <Float64 name="tyreForceYFrontRight" valueReference="25" description="Road-on-tyre force of the front-right wheel along the vehicle y axis" causality="output" variability="continuous" unit="N" displayUnit="kN"/>
    <Float64 name="tyreMomentZFrontRight" valueReference="26" description="Road-on-tyre moment of the front-right wheel about the vertical" causality="output" variability="continuous" unit="N.m"/>
    <Float64 name="boreTorqueFrontLeft" valueReference="27" description="Standstill (Dahl) bore torque of the front-left tyre before blending, −kψ·z" causality="output" variability="continuous" unit="N.m"/>
    <Float64 name="boreTorqueFrontRight" valueReference="28" description="Standstill (Dahl) bore torque of the front-right tyre before blending" causality="output" variability="continuous" unit="N.m"/>
    <Float64 name="kingpinMomentFrontLeft" valueReference="29" description="Moment of the front-left road-on-tyre wrench about the kingpin axis" causality="output" variability="continuous" unit="N.m"/>
    <Float64 name="kingpinMomentFrontRight" valueReference="30" description="Moment of the front-right road-on-tyre wrench about the kingpin axis" causality="output" variability="continuous" unit="N.m"/>
    <Float64 name="rackForceReference" valueReference="31" description="Reference rack force Fr by virtual power (eqs 10-14) plus rack friction; positive when it resists +rackPosition" causality="output" variability="continuous" unit="N" displayUnit="kN"/>
    <Float64 name="lowerBallJointX" valueReference="32" description="Lower ball joint Q of the left wheel, x (forward)" causality="parameter" variability="fixed" unit="m" start="0.0105" min="-1" max="1"/>
    <Float64 name="lowerBallJointY" valueReference="33" description="Lower ball joint Q of the left wheel, y (left)" causality="parameter" variability="fixed" unit="m" start="0.7131" min="0" max="2"/>
    <Float64 name="lowerBallJointZ" valueReference="34" description="Lower ball joint Q of the left wheel, z (up from the ground)" causality="parameter" variability="fixed" unit="m" start="0.16" min="-0.5" max="2"/>
    <Float64 name="strutTopX" valueReference="35" description="Strut top mount C of the left wheel, x" causality="parameter" variability="fixed" unit="m" start="-0.0399" min="-1" max="1"/>
    <Float64 name="strutTopY" valueReference="36" description="Strut top mount C of the left wheel, y" causality="parameter" variability="fixed" unit="m" start="0.5468" min="0" max="2"/>
    <Float64 name="strutTopZ" valueReference="37" description="Strut top mount C of the left wheel, z" causality="parameter" variability="fixed" unit="m" start="0.88" min="-0.5" max="2"/>
    <Float64 name="tieRodOuterX" valueReference="38" description="Tie-rod outer point F (steering-arm end) of the left wheel, x" causality="parameter" variability="fixed" unit="m" start="-0.1295" min="-1" max="1"/>
    <Float64 name="tieRodOuterY" valueReference="39" description="Tie-rod outer point F of the left wheel, y" causality="parameter" variability="fixed" unit="m" start="0.6735" min="0" max="2"/>
    <Float64 name="tieRodOuterZ" valueReference="40" description="Tie-rod outer point F of the left wheel, z" causality="parameter" variability="fixed" unit="m" start="0.25" min="-0.5" max="2"/>
    <Float64 name="tieRodInnerX" valueReference="41" description="Tie-rod inner point W0 of the left wheel at rackPosition = 0, x" causality="parameter" variability="fixed" unit="m" start="-0.1295" min="-1" max="1"/>
    <Float64 name="tieRodInnerY" valueReference="42" description="Tie-rod inner point W0 of the left wheel at rackPosition = 0, y" causality="parameter" variability="fixed" unit="m" start="0.36" min="0" max="2"/>
    <Float64 name="tieRodInnerZ" valueReference="43" description="Tie-rod inner point W0 of the left wheel at rackPosition = 0, z" causality="parameter" variability="fixed" unit="m" start="0.25" min="-0.5" max="2"/>
    <Float64 name="contactPointX" valueReference="44" description="Tyre contact point of the left wheel at rackPosition = 0, x" causality="parameter" variability="fixed" unit="m" start="0" min="-1" max="1"/>
    <Float64 name="contactPointY" valueReference="45" description="Tyre contact point of the left wheel at rackPosition = 0, y (half track)" causality="parameter" variability="fixed" unit="m" start="0.76" min="0" max="2"/>
    <Float64 name="contactPointZ" valueReference="46" description="Tyre contact point of the left wheel at rackPosition = 0, z" causality="parameter" variability="fixed" unit="m" start="0" min="-0.5" max="0.5"/>
    <Float64 name="frontAxleDistance" valueReference="47" description="Distance lf from the centre of gravity forward to the front axle (slip kinematics)" causality="parameter" variability="fixed" unit="m" start="1.371" min="0" max="5"/>
    <String name="tyreFile" valueReference="48" description="PAC2002 (MF 5.2) tyre property file: a path relative to the FMU's resources folder, or absolute" causality="parameter" variability="fixed">
      <Start value="tires/Sedan_Pac02Tire.tir"/>
    </String>
    <Float64 name="parkingFriction" valueReference="49" description="Friction coefficient μ of the non-rolling tyre (bore torque limit)" causality="parameter" variability="fixed" start="0.9" min="0" max="3"/>
    <Float64 name="contactPatchRadius" valueReference="50" description="Radius Rc of the circular contact patch: Mmax = (2/3)·μ·Fz·Rc" causality="parameter" variability="fixed" unit="m" displayUnit="mm" start="0.085" min="0" max="0.5"/>
    <Float64 name="boreStiffness" valueReference="51" description="Dahl bore stiffness kψ of the non-rolling tyre" causality="parameter" variability="fixed" unit="N.m/rad" start="3000" min="1" max="1000000"/>
    <Float64 name="rackFriction" valueReference="52" description="Rack and column Coulomb friction Fc, referred to the rack" causality="parameter" variability="fixed" unit="N" start="300" min="0" max="10000"/>
    <Float64 name="rackFrictionSpeed" valueReference="53" description="Smoothing speed v_s of the rack friction Fc·tanh(u̇r/v_s)" causality="parameter" variability="fixed" unit="m/s" displayUnit="mm/s" start="0.002" min="0.000001" max="1"/>
    <Float64 name="standstillBlendSpeed" valueReference="54" description="Wheel speed above which the rolling tyre fully replaces the standstill model; 0 = the tyre file's VXLOW" causality="parameter" variability="fixed" unit="m/s" start="0" min="0" max="20"/>
    <Float64 name="rackTravelLimit" valueReference="55" description="|rackPosition| beyond this logs a warning (the kinematics still hold up to the mechanism's reach)" causality="parameter" variability="fixed" unit="m" displayUnit="mm" start="0.08" min="0.001" max="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="11" dependencies="1" dependenciesKind="dependent"/>
    <Output valueReference="12" dependencies="1" dependenciesKind="dependent"/>
    <Output valueReference="13" dependencies="1" dependenciesKind="dependent"/>
    <Output valueReference="14" dependencies="1" dependenciesKind="dependent"/>
    <Output valueReference="15" dependencies="1" dependenciesKind="dependent"/>
    <Output valueReference="16" dependencies="1" dependenciesKind="dependent"/>
    <Output valueReference="17" dependencies="1" dependenciesKind="dependent"/>
    <Output valueReference="18" dependencies="1" dependenciesKind="dependent"/>
    <Output valueReference="19" dependencies="1 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="20" dependencies="1 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="21" dependencies="1 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="22" dependencies="1 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="23" dependencies="1 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="24" dependencies="1 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="25" dependencies="1 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="26" dependencies="1 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="27" dependencies="1 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="28" dependencies="1 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="29" dependencies="1 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="30" dependencies="1 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="31" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="17"/>
    <InitialUnknown valueReference="18"/>
    <InitialUnknown valueReference="19"/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="21"/>
    <InitialUnknown valueReference="22"/>
    <InitialUnknown valueReference="23"/>
    <InitialUnknown valueReference="24"/>
    <InitialUnknown valueReference="25"/>
    <InitialUnknown valueReference="26"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
  </ModelStructure>
</fmiModelDescription>
