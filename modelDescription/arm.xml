<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="exo-cosim elbow arm" guid="{a6c78030-efaf-d816-17d4-a1b087e3829f}" description="Forearm about the elbow as a point mass (eq. 23 of Ibarra, Moussa, Lauber, ACC 2024) driven by the robot torque and a parametric human torque" author="exo-cosim contributors" version="0.1.0" generationTool="fmi2-slave 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="arm" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Angle">
      <Real quantity="Angle" unit="rad"/>
    </SimpleType>
    <SimpleType name="AngularVelocity">
      <Real quantity="AngularVelocity" unit="rad/s"/>
    </SimpleType>
    <SimpleType name="Frequency">
      <Real quantity="Frequency" unit="1/s"/>
    </SimpleType>
    <SimpleType name="MomentOfInertia">
      <Real quantity="MomentOfInertia" unit="kg.m2"/>
    </SimpleType>
    <SimpleType name="Torque">
      <Real quantity="Torque" unit="N.m"/>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Log events and state changes"/>
    <Category name="logSingularLinearSystems" description="Log singular linear systems"/>
    <Category name="logNonlinearSystems" description="Log nonlinear systems"/>
    <Category name="logDynamicStateSelection" description="Log dynamic state selection"/>
    <Category name="logStatusWarning" description="Log messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Log messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Log messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Log messages with status fmi2Fatal"/>
    <Category name="logStatusPending" description="Log messages with status fmi2Pending"/>
    <Category name="logAll" description="Log everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="tau_robot" valueReference="0" description="Robot (exoskeleton) torque at the elbow, held over each step" causality="input" variability="continuous">
      <Real declaredType="Torque" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="10" description="Elbow angle" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot" valueReference="11" description="Elbow angular velocity" causality="output" variability="continuous">
      <Real declaredType="AngularVelocity"/>
    </ScalarVariable>
    <ScalarVariable name="tau_human" valueReference="12" description="Torque the human applies at the elbow" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="inertia" valueReference="20" description="Forearm inertia about the elbow I (default: arm26&apos;s forearm)" causality="parameter" variability="fixed">
      <Real declaredType="MomentOfInertia" start="0.0705"/>
    </ScalarVariable>
    <ScalarVariable name="gravity_torque" valueReference="21" description="Peak gravity torque G of I theta&apos;&apos; = tau_robot + tau_human - G sin(theta) (default: arm26&apos;s forearm)" causality="parameter" variability="fixed">
      <Real declaredType="Torque" start="2.727"/>
    </ScalarVariable>
    <ScalarVariable name="theta_start" valueReference="22" description="Elbow angle at the start time" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot_start" valueReference="23" description="Elbow angular velocity at the start time" causality="parameter" variability="fixed">
      <Real declaredType="AngularVelocity" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="human_amplitude[1]" valueReference="30" description="Amplitudes a_k of tau_human = a_1 sin(w_1 t + p_1) + a_2 sin(w_2 t + p_2)" causality="parameter" variability="fixed">
      <Real declaredType="Torque" start="1.2"/>
    </ScalarVariable>
    <ScalarVariable name="human_amplitude[2]" valueReference="31" description="Amplitudes a_k of tau_human = a_1 sin(w_1 t + p_1) + a_2 sin(w_2 t + p_2)" causality="parameter" variability="fixed">
      <Real declaredType="Torque" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="human_omega[1]" valueReference="32" description="Angular frequencies w_k of the human torque terms (rad/s)" causality="parameter" variability="fixed">
      <Real declaredType="Frequency" start="0.9"/>
    </ScalarVariable>
    <ScalarVariable name="human_omega[2]" valueReference="33" description="Angular frequencies w_k of the human torque terms (rad/s)" causality="parameter" variability="fixed">
      <Real declaredType="Frequency" start="2.3"/>
    </ScalarVariable>
    <ScalarVariable name="human_phase[1]" valueReference="34" description="Phases p_k of the human torque terms" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="human_phase[2]" valueReference="35" description="Phases p_k of the human torque terms" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2" dependencies="7"/>
      <Unknown index="3" dependencies="8"/>
      <Unknown index="4" dependencies="9 10 11 12 13 14"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
