<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="SuperTwistingSMC" guid="{6d0c8a52-3f1e-4b7a-9c2d-51a7e0b3f106}"
  description="Super-twisting sliding mode controller: tau = tau_eq - k1 |S|^(1/2) sgn(S) + v, dv/dt = -k2 sgn(S)"
  generationTool="smc-fmu 0.2.1" version="0.2.1"
  author="The smc-fmu authors" copyright="Copyright (c) 2026 The smc-fmu authors" license="MIT (see documentation/LICENSE.txt)" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="SuperTwistingSMC" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/s"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <!-- No BaseUnit: the exponents of N.m per (rad/s)^(1/2) are not whole numbers. -->
    <Unit name="N.m/(rad/s)^(1/2)"/>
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
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="q[1]" valueReference="0" causality="input" variability="continuous" description="Measured Euler angle (alpha)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="q[2]" valueReference="1" causality="input" variability="continuous" description="Measured Euler angle (beta)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="q[3]" valueReference="2" causality="input" variability="continuous" description="Measured Euler angle (gamma)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="dq[1]" valueReference="3" causality="input" variability="continuous" description="Measured Euler angle rate (alpha)">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="dq[2]" valueReference="4" causality="input" variability="continuous" description="Measured Euler angle rate (beta)">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="dq[3]" valueReference="5" causality="input" variability="continuous" description="Measured Euler angle rate (gamma)">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="q_ref_in[1]" valueReference="6" causality="input" variability="continuous" description="External reference angle, used when reference = 0 (alpha)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="q_ref_in[2]" valueReference="7" causality="input" variability="continuous" description="External reference angle, used when reference = 0 (beta)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="q_ref_in[3]" valueReference="8" causality="input" variability="continuous" description="External reference angle, used when reference = 0 (gamma)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="dq_ref_in[1]" valueReference="9" causality="input" variability="continuous" description="External reference rate, used when reference = 0 (alpha)">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="dq_ref_in[2]" valueReference="10" causality="input" variability="continuous" description="External reference rate, used when reference = 0 (beta)">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="dq_ref_in[3]" valueReference="11" causality="input" variability="continuous" description="External reference rate, used when reference = 0 (gamma)">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="ddq_ref_in[1]" valueReference="12" causality="input" variability="continuous" description="External reference acceleration, used when reference = 0 (alpha)">
      <Real unit="rad/s2" start="0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="ddq_ref_in[2]" valueReference="13" causality="input" variability="continuous" description="External reference acceleration, used when reference = 0 (beta)">
      <Real unit="rad/s2" start="0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="ddq_ref_in[3]" valueReference="14" causality="input" variability="continuous" description="External reference acceleration, used when reference = 0 (gamma)">
      <Real unit="rad/s2" start="0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="tau[1]" valueReference="15" causality="output" variability="discrete" initial="calculated" description="Control torque, held over the communication step (alpha)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="tau[2]" valueReference="16" causality="output" variability="discrete" initial="calculated" description="Control torque, held over the communication step (beta)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="tau[3]" valueReference="17" causality="output" variability="discrete" initial="calculated" description="Control torque, held over the communication step (gamma)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="q_ref[1]" valueReference="18" causality="output" variability="discrete" initial="calculated" description="Reference angle in use (alpha)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="q_ref[2]" valueReference="19" causality="output" variability="discrete" initial="calculated" description="Reference angle in use (beta)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="q_ref[3]" valueReference="20" causality="output" variability="discrete" initial="calculated" description="Reference angle in use (gamma)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="e[1]" valueReference="21" causality="output" variability="discrete" initial="calculated" description="Tracking error e = q - q_ref (alpha)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="e[2]" valueReference="22" causality="output" variability="discrete" initial="calculated" description="Tracking error e = q - q_ref (beta)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="e[3]" valueReference="23" causality="output" variability="discrete" initial="calculated" description="Tracking error e = q - q_ref (gamma)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="S[1]" valueReference="24" causality="output" variability="discrete" initial="calculated" description="Sliding surface (alpha)">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="S[2]" valueReference="25" causality="output" variability="discrete" initial="calculated" description="Sliding surface (beta)">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="S[3]" valueReference="26" causality="output" variability="discrete" initial="calculated" description="Sliding surface (gamma)">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="lambda[1]" valueReference="27" causality="parameter" variability="tunable" initial="exact" description="Sliding surface slope (alpha)">
      <Real unit="1/s" min="0" start="5"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="lambda[2]" valueReference="28" causality="parameter" variability="tunable" initial="exact" description="Sliding surface slope (beta)">
      <Real unit="1/s" min="0" start="5"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="lambda[3]" valueReference="29" causality="parameter" variability="tunable" initial="exact" description="Sliding surface slope (gamma)">
      <Real unit="1/s" min="0" start="5"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="Ia_hat" valueReference="30" causality="parameter" variability="tunable" initial="exact" description="Controller model: transverse inertia">
      <Real unit="kg.m2" min="0" start="0.01"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="Ic_hat" valueReference="31" causality="parameter" variability="tunable" initial="exact" description="Controller model: axial inertia">
      <Real unit="kg.m2" min="0" start="0.016"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="surface" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="Sliding surface: 1 = PD (S = de + lambda e), 2 = PID (S = de + lambda e + lambda^2/4 integral(e))">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="tau_max[1]" valueReference="33" causality="parameter" variability="tunable" initial="exact" description="Torque limit, 0 = unlimited (alpha)">
      <Real unit="N.m" min="0" start="0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="tau_max[2]" valueReference="34" causality="parameter" variability="tunable" initial="exact" description="Torque limit, 0 = unlimited (beta)">
      <Real unit="N.m" min="0" start="0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="tau_max[3]" valueReference="35" causality="parameter" variability="tunable" initial="exact" description="Torque limit, 0 = unlimited (gamma)">
      <Real unit="N.m" min="0" start="0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="reference" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="Reference: 0 = external inputs, 1 = step, 2 = sine">
      <Integer min="0" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="step_target[1]" valueReference="37" causality="parameter" variability="tunable" initial="exact" description="Step reference target angle (alpha)">
      <Real unit="rad" start="1"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="step_target[2]" valueReference="38" causality="parameter" variability="tunable" initial="exact" description="Step reference target angle (beta)">
      <Real unit="rad" start="1.7853981633974483"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="step_target[3]" valueReference="39" causality="parameter" variability="tunable" initial="exact" description="Step reference target angle (gamma)">
      <Real unit="rad" start="1"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="step_time" valueReference="40" causality="parameter" variability="tunable" initial="exact" description="Time of the step; before it the reference holds the angle measured at the first communication point">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="sine_offset[1]" valueReference="41" causality="parameter" variability="tunable" initial="exact" description="Sine reference offset (alpha)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="sine_offset[2]" valueReference="42" causality="parameter" variability="tunable" initial="exact" description="Sine reference offset (beta)">
      <Real unit="rad" start="0.7853981633974483"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="sine_offset[3]" valueReference="43" causality="parameter" variability="tunable" initial="exact" description="Sine reference offset (gamma)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="sine_amplitude[1]" valueReference="44" causality="parameter" variability="tunable" initial="exact" description="Sine reference amplitude (alpha)">
      <Real unit="rad" start="0.5"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="sine_amplitude[2]" valueReference="45" causality="parameter" variability="tunable" initial="exact" description="Sine reference amplitude (beta)">
      <Real unit="rad" start="0.5"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="sine_amplitude[3]" valueReference="46" causality="parameter" variability="tunable" initial="exact" description="Sine reference amplitude (gamma)">
      <Real unit="rad" start="0.5"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="sine_frequency" valueReference="47" causality="parameter" variability="tunable" initial="exact" description="Sine reference frequency">
      <Real unit="Hz" min="0" start="0.5"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="k1[1]" valueReference="48" causality="parameter" variability="tunable" initial="exact" description="Gain of the |S|^(1/2) term, in N.m per (rad/s)^(1/2) (alpha)">
      <Real unit="N.m/(rad/s)^(1/2)" min="0" start="0.74"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="k1[2]" valueReference="49" causality="parameter" variability="tunable" initial="exact" description="Gain of the |S|^(1/2) term, in N.m per (rad/s)^(1/2) (beta)">
      <Real unit="N.m/(rad/s)^(1/2)" min="0" start="0.74"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="k1[3]" valueReference="50" causality="parameter" variability="tunable" initial="exact" description="Gain of the |S|^(1/2) term, in N.m per (rad/s)^(1/2) (gamma)">
      <Real unit="N.m/(rad/s)^(1/2)" min="0" start="0.74"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="k2[1]" valueReference="51" causality="parameter" variability="tunable" initial="exact" description="Gain of the integral term dv/dt = -k2 sgn(S) (alpha)">
      <Real unit="N.m/s" min="0" start="16.6"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="k2[2]" valueReference="52" causality="parameter" variability="tunable" initial="exact" description="Gain of the integral term dv/dt = -k2 sgn(S) (beta)">
      <Real unit="N.m/s" min="0" start="16.6"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="k2[3]" valueReference="53" causality="parameter" variability="tunable" initial="exact" description="Gain of the integral term dv/dt = -k2 sgn(S) (gamma)">
      <Real unit="N.m/s" min="0" start="16.6"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="16" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"/>
      <Unknown index="17" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"/>
      <Unknown index="18" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"/>
      <Unknown index="19" dependencies="1 7"/>
      <Unknown index="20" dependencies="2 8"/>
      <Unknown index="21" dependencies="3 9"/>
      <Unknown index="22" dependencies="1 7"/>
      <Unknown index="23" dependencies="2 8"/>
      <Unknown index="24" dependencies="3 9"/>
      <Unknown index="25" dependencies="1 4 7 10"/>
      <Unknown index="26" dependencies="2 5 8 11"/>
      <Unknown index="27" dependencies="3 6 9 12"/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="27"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
