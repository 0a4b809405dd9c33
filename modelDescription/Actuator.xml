<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Actuator" guid="{6d0c8a52-3f1e-4b7a-9c2d-51a7e0b3f107}"
  description="Actuator: commanded torque to applied torque per axis, through a torque limit, a pure delay, a slew-rate limit and one or two first-order lags, integrated exactly over each step"
  generationTool="smc-fmu 0.2.1" version="0.2.1"
  author="The smc-fmu authors" copyright="Copyright (c) 2026 The smc-fmu authors" license="MIT (see documentation/LICENSE.txt)" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Actuator" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/s"><BaseUnit kg="1" m="2" s="-3"/></Unit>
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
    <ScalarVariable name="tau_cmd[1]" valueReference="0" causality="input" variability="continuous" description="Commanded torque, from the controller (alpha)">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="tau_cmd[2]" valueReference="1" causality="input" variability="continuous" description="Commanded torque, from the controller (beta)">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="tau_cmd[3]" valueReference="2" causality="input" variability="continuous" description="Commanded torque, from the controller (gamma)">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="tau[1]" valueReference="3" causality="output" variability="continuous" initial="calculated" description="Applied torque, the torque the rotor feels (alpha)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="tau[2]" valueReference="4" causality="output" variability="continuous" initial="calculated" description="Applied torque, the torque the rotor feels (beta)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="tau[3]" valueReference="5" causality="output" variability="continuous" initial="calculated" description="Applied torque, the torque the rotor feels (gamma)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="order" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="Order of the lag after the rate limiter: 1 = one first-order lag, 2 = two in series (1/(mu s + 1)^2, critically damped)">
      <Integer min="1" max="2" start="2"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="mu" valueReference="7" causality="parameter" variability="tunable" initial="exact" description="Time constant of each lag; 0 = no lag">
      <Real unit="s" min="0" start="0.002"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="delay" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="Pure delay of the command; at most 262142 communication steps (delay / step), a longer one fails the first step">
      <Real unit="s" min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="tau_limit" valueReference="9" causality="parameter" variability="tunable" initial="exact" description="Torque limit, applied to the command before the delay; 0 = unlimited">
      <Real unit="N.m" min="0" start="0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="rate_limit" valueReference="10" causality="parameter" variability="tunable" initial="exact" description="Slew-rate limit of the torque, before the lags; 0 = unlimited">
      <Real unit="N.m/s" min="0" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="1"/>
      <Unknown index="5" dependencies="2"/>
      <Unknown index="6" dependencies="3"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
