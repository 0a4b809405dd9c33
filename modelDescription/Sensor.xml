<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Sensor" guid="{6d0c8a52-3f1e-4b7a-9c2d-51a7e0b3f108}"
  description="Sensor: the rotor's angles and rates as a digital sensor reports them at each sample: encoder quantization, seeded white noise, a delay in samples, and the rate measured or estimated from the angle"
  generationTool="smc-fmu 0.2.1" version="0.2.1"
  author="The smc-fmu authors" copyright="Copyright (c) 2026 The smc-fmu authors" license="MIT (see documentation/LICENSE.txt)" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Sensor" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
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
    <ScalarVariable name="q[1]" valueReference="0" causality="input" variability="continuous" description="Euler angle of the rotor, from the plant (alpha)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="q[2]" valueReference="1" causality="input" variability="continuous" description="Euler angle of the rotor, from the plant (beta)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="q[3]" valueReference="2" causality="input" variability="continuous" description="Euler angle of the rotor, from the plant (gamma)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="dq[1]" valueReference="3" causality="input" variability="continuous" description="Euler angle rate of the rotor, from the plant (alpha)">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="dq[2]" valueReference="4" causality="input" variability="continuous" description="Euler angle rate of the rotor, from the plant (beta)">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="dq[3]" valueReference="5" causality="input" variability="continuous" description="Euler angle rate of the rotor, from the plant (gamma)">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="q_meas[1]" valueReference="6" causality="output" variability="discrete" initial="calculated" description="Measured Euler angle, held over the step (alpha)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="q_meas[2]" valueReference="7" causality="output" variability="discrete" initial="calculated" description="Measured Euler angle, held over the step (beta)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="q_meas[3]" valueReference="8" causality="output" variability="discrete" initial="calculated" description="Measured Euler angle, held over the step (gamma)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="dq_meas[1]" valueReference="9" causality="output" variability="discrete" initial="calculated" description="Measured or estimated Euler angle rate, held over the step (alpha)">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="dq_meas[2]" valueReference="10" causality="output" variability="discrete" initial="calculated" description="Measured or estimated Euler angle rate, held over the step (beta)">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="dq_meas[3]" valueReference="11" causality="output" variability="discrete" initial="calculated" description="Measured or estimated Euler angle rate, held over the step (gamma)">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="counts" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="Encoder counts per revolution: the angle is rounded to the nearest multiple of 2 pi / counts; 0 = no quantization">
      <Integer min="0" start="4096"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="noise_q" valueReference="13" causality="parameter" variability="tunable" initial="exact" description="Standard deviation of the white noise added to each angle sample">
      <Real unit="rad" min="0" start="0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="noise_dq" valueReference="14" causality="parameter" variability="tunable" initial="exact" description="Standard deviation of the white noise added to each rate sample (velocity = 0)">
      <Real unit="rad/s" min="0" start="0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="seed" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="Seed of the splitmix64 noise generator; sample n's noise depends only on (seed, n)">
      <Integer min="0" start="1"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="delay" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="Delay in samples (communication steps): sample n reports the measurement of sample n - delay">
      <Integer min="0" max="1000" start="0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="velocity" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="Rate output: 0 = the rotor's dq plus noise, 1 = estimated from the reported angle (backward difference through a first-order low-pass of time constant filter)">
      <Integer min="0" max="1" start="1"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="filter" valueReference="18" causality="parameter" variability="tunable" initial="exact" description="Time constant of the velocity estimate's low-pass; 0 = the raw backward difference">
      <Real unit="s" min="0" start="0.002"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies="1"/>
      <Unknown index="8" dependencies="2"/>
      <Unknown index="9" dependencies="3"/>
      <Unknown index="10" dependencies="1 4"/>
      <Unknown index="11" dependencies="2 5"/>
      <Unknown index="12" dependencies="3 6"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
