<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="SphericalMotor" guid="{6d0c8a52-3f1e-4b7a-9c2d-51a7e0b3f101}"
  description="3-DOF spherical motor: rigid axisymmetric rotor in ZYZ Euler angles, H(q) q'' + B(q) v1 + C(q) v2 = tau + tau_dist, with forward kinematics and a reproducible disturbance (held or band-limited)"
  generationTool="smc-fmu 0.2.1" version="0.2.1"
  author="The smc-fmu authors" copyright="Copyright (c) 2026 The smc-fmu authors" license="MIT (see documentation/LICENSE.txt)" variableNamingConvention="structured" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="SphericalMotor" needsExecutionTool="false" completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="SphericalMotor" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Information on initialization, steps and state changes (fmi2OK)"/>
    <Category name="logCalls" description="Every FMI function call with its arguments (fmi2OK); off at instantiation even with loggingOn, on by fmi2SetDebugLogging"/>
    <Category name="logStatusWarning" description="Messages returned with fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages returned with fmi2Discard"/>
    <Category name="logStatusError" description="Messages returned with fmi2Error"/>
    <Category name="logStatusFatal" description="Messages returned with fmi2Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="8.0" stepSize="0.001"/>
  <!-- Which variables the event indicators are (FMI 2.0 only counts them; the FMI 3.0
       description, generated from this one, lists them as EventIndicator elements), and
       which outputs and derivatives depend on time directly, through the disturbance
       (FMI 2.0 has no time variable to list; the FMI 3.0 description lists time). -->
  <VendorAnnotations>
    <Tool name="smc-fmu">
      <Interface>
        <EventIndicator valueReference="42"/>
        <DependsOnTime valueReference="33"/>
        <DependsOnTime valueReference="34"/>
        <DependsOnTime valueReference="35"/>
        <DependsOnTime valueReference="37"/>
        <DependsOnTime valueReference="38"/>
        <DependsOnTime valueReference="39"/>
      </Interface>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="Ia" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="Transverse moment of inertia Ixx = Iyy of the rotor">
      <Real unit="kg.m2" min="0" start="0.01"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="Ic" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="Axial moment of inertia Izz of the rotor">
      <Real unit="kg.m2" min="0" start="0.016"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="q0[1]" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="Initial Euler angle (alpha)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="q0[2]" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="Initial Euler angle (beta)">
      <Real unit="rad" start="0.7853981633974483"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="q0[3]" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Initial Euler angle (gamma)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="dq0[1]" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Initial Euler angle rate (alpha)">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="dq0[2]" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="Initial Euler angle rate (beta)">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="dq0[3]" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="Initial Euler angle rate (gamma)">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="disturbance_std" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="Standard deviation (RMS per axis) of the external disturbance torque, 0 = off">
      <Real unit="N.m" min="0" start="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="disturbance_hold" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="Hold time T of the piecewise constant disturbance (disturbance_kind = 0)">
      <Real unit="s" min="0" start="0.01"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="disturbance_seed" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="Seed of the splitmix64 disturbance generator (both kinds)">
      <Integer min="0" start="2016"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="max_substep" valueReference="11" causality="parameter" variability="tunable" initial="exact" description="Longest RK4 substep; each communication step is split into the fewest equal substeps no longer than this">
      <Real unit="s" min="0" start="0.0001"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="tau[1]" valueReference="12" causality="input" variability="continuous" description="Generalized torque input conjugate to the Euler angle (alpha)">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="tau[2]" valueReference="13" causality="input" variability="continuous" description="Generalized torque input conjugate to the Euler angle (beta)">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="tau[3]" valueReference="14" causality="input" variability="continuous" description="Generalized torque input conjugate to the Euler angle (gamma)">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="q[1]" valueReference="15" causality="output" variability="continuous" initial="calculated" description="Euler angle, ZYZ convention (alpha)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="q[2]" valueReference="16" causality="output" variability="continuous" initial="calculated" description="Euler angle, ZYZ convention (beta)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="q[3]" valueReference="17" causality="output" variability="continuous" initial="calculated" description="Euler angle, ZYZ convention (gamma)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="dq[1]" valueReference="18" causality="output" variability="continuous" initial="calculated" description="Euler angle rate (alpha)">
      <Real derivative="16" unit="rad/s"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="dq[2]" valueReference="19" causality="output" variability="continuous" initial="calculated" description="Euler angle rate (beta)">
      <Real derivative="17" unit="rad/s"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="dq[3]" valueReference="20" causality="output" variability="continuous" initial="calculated" description="Euler angle rate (gamma)">
      <Real derivative="18" unit="rad/s"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="R[1,1]" valueReference="21" causality="output" variability="continuous" initial="calculated" description="Rotation matrix Rz(alpha) Ry(beta) Rz(gamma), row 1 column 1">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="R[1,2]" valueReference="22" causality="output" variability="continuous" initial="calculated" description="Rotation matrix Rz(alpha) Ry(beta) Rz(gamma), row 1 column 2">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="R[1,3]" valueReference="23" causality="output" variability="continuous" initial="calculated" description="Rotation matrix Rz(alpha) Ry(beta) Rz(gamma), row 1 column 3">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="R[2,1]" valueReference="24" causality="output" variability="continuous" initial="calculated" description="Rotation matrix Rz(alpha) Ry(beta) Rz(gamma), row 2 column 1">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="R[2,2]" valueReference="25" causality="output" variability="continuous" initial="calculated" description="Rotation matrix Rz(alpha) Ry(beta) Rz(gamma), row 2 column 2">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="R[2,3]" valueReference="26" causality="output" variability="continuous" initial="calculated" description="Rotation matrix Rz(alpha) Ry(beta) Rz(gamma), row 2 column 3">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="R[3,1]" valueReference="27" causality="output" variability="continuous" initial="calculated" description="Rotation matrix Rz(alpha) Ry(beta) Rz(gamma), row 3 column 1">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="R[3,2]" valueReference="28" causality="output" variability="continuous" initial="calculated" description="Rotation matrix Rz(alpha) Ry(beta) Rz(gamma), row 3 column 2">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="R[3,3]" valueReference="29" causality="output" variability="continuous" initial="calculated" description="Rotation matrix Rz(alpha) Ry(beta) Rz(gamma), row 3 column 3">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="shaft[1]" valueReference="30" causality="output" variability="continuous" initial="calculated" description="Shaft direction R e_z, x component">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="shaft[2]" valueReference="31" causality="output" variability="continuous" initial="calculated" description="Shaft direction R e_z, y component">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="shaft[3]" valueReference="32" causality="output" variability="continuous" initial="calculated" description="Shaft direction R e_z, z component">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="tau_dist[1]" valueReference="33" causality="output" variability="continuous" initial="calculated" description="External disturbance torque currently applied (alpha)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="tau_dist[2]" valueReference="34" causality="output" variability="continuous" initial="calculated" description="External disturbance torque currently applied (beta)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="tau_dist[3]" valueReference="35" causality="output" variability="continuous" initial="calculated" description="External disturbance torque currently applied (gamma)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="energy" valueReference="36" causality="output" variability="continuous" initial="calculated" description="Kinetic energy of the rotor">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="ddq[1]" valueReference="37" causality="local" variability="continuous" initial="calculated" description="Euler angle acceleration, the derivative of dq (alpha)">
      <Real derivative="19" unit="rad/s2"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="ddq[2]" valueReference="38" causality="local" variability="continuous" initial="calculated" description="Euler angle acceleration, the derivative of dq (beta)">
      <Real derivative="20" unit="rad/s2"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="ddq[3]" valueReference="39" causality="local" variability="continuous" initial="calculated" description="Euler angle acceleration, the derivative of dq (gamma)">
      <Real derivative="21" unit="rad/s2"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="disturbance_kind" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="Kind of the external disturbance: 0 = held (piecewise constant Gaussian, new every disturbance_hold), 1 = band-limited (seeded multisine below disturbance_bandwidth, smooth in time)">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="disturbance_bandwidth" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="Upper frequency limit of the band-limited disturbance (disturbance_kind = 1): 8 sines per axis at frequencies in [0.1, 1) times this">
      <Real unit="Hz" min="0" start="2"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="singularity_indicator" valueReference="42" causality="local" variability="continuous" initial="calculated" description="Event indicator of the Euler-angle singularity: s sin(beta) - 2e-6, s the sign of sin(beta) at the last event update (of sin(beta) itself before the first); it falls below zero as beta nears a multiple of pi">
      <Real unit="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="16" dependencies="16"/>
      <Unknown index="17" dependencies="17"/>
      <Unknown index="18" dependencies="18"/>
      <Unknown index="19" dependencies="19"/>
      <Unknown index="20" dependencies="20"/>
      <Unknown index="21" dependencies="21"/>
      <Unknown index="22" dependencies="16 17 18"/>
      <Unknown index="23" dependencies="16 17 18"/>
      <Unknown index="24" dependencies="16 17 18"/>
      <Unknown index="25" dependencies="16 17 18"/>
      <Unknown index="26" dependencies="16 17 18"/>
      <Unknown index="27" dependencies="16 17 18"/>
      <Unknown index="28" dependencies="16 17 18"/>
      <Unknown index="29" dependencies="16 17 18"/>
      <Unknown index="30" dependencies="16 17 18"/>
      <Unknown index="31" dependencies="16 17"/>
      <Unknown index="32" dependencies="16 17"/>
      <Unknown index="33" dependencies="16 17"/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies="17 19 20 21"/>
    </Outputs>
    <Derivatives>
      <Unknown index="19" dependencies="19"/>
      <Unknown index="20" dependencies="20"/>
      <Unknown index="21" dependencies="21"/>
      <Unknown index="38" dependencies="13 14 15 17 19 20 21"/>
      <Unknown index="39" dependencies="13 14 15 17 19 20 21"/>
      <Unknown index="40" dependencies="13 14 15 17 19 20 21"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="16" dependencies="3"/>
      <Unknown index="17" dependencies="4"/>
      <Unknown index="18" dependencies="5"/>
      <Unknown index="19" dependencies="6"/>
      <Unknown index="20" dependencies="7"/>
      <Unknown index="21" dependencies="8"/>
      <Unknown index="22" dependencies="3 4 5"/>
      <Unknown index="23" dependencies="3 4 5"/>
      <Unknown index="24" dependencies="3 4 5"/>
      <Unknown index="25" dependencies="3 4 5"/>
      <Unknown index="26" dependencies="3 4 5"/>
      <Unknown index="27" dependencies="3 4 5"/>
      <Unknown index="28" dependencies="3 4 5"/>
      <Unknown index="29" dependencies="3 4 5"/>
      <Unknown index="30" dependencies="3 4 5"/>
      <Unknown index="31" dependencies="3 4"/>
      <Unknown index="32" dependencies="3 4"/>
      <Unknown index="33" dependencies="3 4"/>
      <Unknown index="34" dependencies="9 10 11 41 42"/>
      <Unknown index="35" dependencies="9 10 11 41 42"/>
      <Unknown index="36" dependencies="9 10 11 41 42"/>
      <Unknown index="37" dependencies="1 2 4 6 7 8"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
