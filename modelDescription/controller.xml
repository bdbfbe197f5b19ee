<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="exo-cosim elbow controller" guid="{cfd286c8-659c-c525-b9ad-d8317a03720a}" description="LMI-based computed-torque controller with PDC feedback and a Takagi-Sugeno observer of the human torque for an elbow exoskeleton (Ibarra, Moussa, Lauber, ACC 2024, section IV)" author="exo-cosim contributors" version="0.1.0" generationTool="fmi2-slave 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="controller" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m/s">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="N.m/s2">
      <BaseUnit kg="1" m="2" s="-4"/>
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
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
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
    <SimpleType name="Acceleration">
      <Real quantity="Acceleration" unit="m/s2"/>
    </SimpleType>
    <SimpleType name="Angle">
      <Real quantity="Angle" unit="rad"/>
    </SimpleType>
    <SimpleType name="AngularAcceleration">
      <Real quantity="AngularAcceleration" unit="rad/s2"/>
    </SimpleType>
    <SimpleType name="AngularVelocity">
      <Real quantity="AngularVelocity" unit="rad/s"/>
    </SimpleType>
    <SimpleType name="Frequency">
      <Real quantity="Frequency" unit="1/s"/>
    </SimpleType>
    <SimpleType name="Length">
      <Real quantity="Length" unit="m"/>
    </SimpleType>
    <SimpleType name="Mass">
      <Real quantity="Mass" unit="kg"/>
    </SimpleType>
    <SimpleType name="RotationalDampingConstant">
      <Real quantity="RotationalDampingConstant" unit="N.m.s/rad"/>
    </SimpleType>
    <SimpleType name="RotationalSpringConstant">
      <Real quantity="RotationalSpringConstant" unit="N.m/rad"/>
    </SimpleType>
    <SimpleType name="Torque">
      <Real quantity="Torque" unit="N.m"/>
    </SimpleType>
    <SimpleType name="TorqueAcceleration">
      <Real quantity="TorqueAcceleration" unit="N.m/s2"/>
    </SimpleType>
    <SimpleType name="TorqueRate">
      <Real quantity="TorqueRate" unit="N.m/s"/>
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
    <ScalarVariable name="theta" valueReference="0" description="Measured elbow angle" causality="input" variability="continuous">
      <Real declaredType="Angle" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot" valueReference="1" description="Measured elbow angular velocity" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d_in" valueReference="2" description="Desired elbow angle, used when reference_from_inputs is true" causality="input" variability="continuous">
      <Real declaredType="Angle" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d_dot_in" valueReference="3" description="Desired elbow angular velocity, used when reference_from_inputs is true" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d_ddot_in" valueReference="4" description="Desired elbow angular acceleration, used when reference_from_inputs is true" causality="input" variability="continuous">
      <Real declaredType="AngularAcceleration" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_robot" valueReference="10" description="Robot torque at the elbow, computed-torque law (24) with PDC feedback" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="tau_human_hat" valueReference="11" description="Human torque estimated by the Takagi-Sugeno observer" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d" valueReference="12" description="Desired elbow angle in use" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="theta_hat" valueReference="13" description="Elbow angle estimated by the observer" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot_hat" valueReference="14" description="Elbow angular velocity estimated by the observer" causality="output" variability="continuous">
      <Real declaredType="AngularVelocity"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="20" description="Nominal forearm mass of the controller model" causality="parameter" variability="fixed">
      <Real declaredType="Mass" start="1.53"/>
    </ScalarVariable>
    <ScalarVariable name="l" valueReference="21" description="Nominal distance from the elbow to the point mass" causality="parameter" variability="fixed">
      <Real declaredType="Length" start="0.21"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="22" description="Gravitational acceleration of the controller model" causality="parameter" variability="fixed">
      <Real declaredType="Acceleration" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="z_min" valueReference="23" description="Lower sector bound of the premise sin(theta)/theta (vertex 0)" causality="parameter" variability="fixed">
      <Real start="-0.217"/>
    </ScalarVariable>
    <ScalarVariable name="z_max" valueReference="24" description="Upper sector bound of the premise sin(theta)/theta (vertex 1)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="reference_amplitude" valueReference="25" description="Amplitude A of theta_d = A sin(w t + phi) + c" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="1.57"/>
    </ScalarVariable>
    <ScalarVariable name="reference_omega" valueReference="26" description="Angular frequency w of theta_d = A sin(w t + phi) + c (rad/s)" causality="parameter" variability="fixed">
      <Real declaredType="Frequency" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="reference_phase" valueReference="27" description="Phase phi of theta_d = A sin(w t + phi) + c" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="4.71238898038469"/>
    </ScalarVariable>
    <ScalarVariable name="reference_offset" valueReference="28" description="Offset c of theta_d = A sin(w t + phi) + c" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="reference_from_inputs" valueReference="29" description="Take theta_d and its derivatives from the inputs theta_d_in, theta_d_dot_in, theta_d_ddot_in instead of the sine" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="theta_hat_start" valueReference="30" description="Initial observer estimate of the elbow angle" causality="parameter" variability="fixed">
      <Real declaredType="Angle" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot_hat_start" valueReference="31" description="Initial observer estimate of the elbow angular velocity" causality="parameter" variability="fixed">
      <Real declaredType="AngularVelocity" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_human_hat_start" valueReference="32" description="Initial observer estimate of the human torque" causality="parameter" variability="fixed">
      <Real declaredType="Torque" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_human_dot_hat_start" valueReference="33" description="Initial observer estimate of the human torque&apos;s first derivative" causality="parameter" variability="fixed">
      <Real declaredType="TorqueRate" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_human_ddot_hat_start" valueReference="34" description="Initial observer estimate of the human torque&apos;s second derivative" causality="parameter" variability="fixed">
      <Real declaredType="TorqueAcceleration" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="F0[1]" valueReference="40" description="PDC gain F0 on the tracking error e (vertex z_min); start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real declaredType="RotationalSpringConstant" start="-358.19"/>
    </ScalarVariable>
    <ScalarVariable name="F0[2]" valueReference="41" description="PDC gain F0 on the tracking error rate e&apos; (vertex z_min); start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real declaredType="RotationalDampingConstant" start="-13.4"/>
    </ScalarVariable>
    <ScalarVariable name="F1[1]" valueReference="42" description="PDC gain F1 on the tracking error e (vertex z_max); start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real declaredType="RotationalSpringConstant" start="-399.66"/>
    </ScalarVariable>
    <ScalarVariable name="F1[2]" valueReference="43" description="PDC gain F1 on the tracking error rate e&apos; (vertex z_max); start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real declaredType="RotationalDampingConstant" start="-13.87"/>
    </ScalarVariable>
    <ScalarVariable name="L0[1,1]" valueReference="50" description="Observer gain L0 (vertex z_min), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="15.5"/>
    </ScalarVariable>
    <ScalarVariable name="L0[1,2]" valueReference="51" description="Observer gain L0 (vertex z_min), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="14.52"/>
    </ScalarVariable>
    <ScalarVariable name="L0[2,1]" valueReference="52" description="Observer gain L0 (vertex z_min), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="-23.89"/>
    </ScalarVariable>
    <ScalarVariable name="L0[2,2]" valueReference="53" description="Observer gain L0 (vertex z_min), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="175.71"/>
    </ScalarVariable>
    <ScalarVariable name="L0[3,1]" valueReference="54" description="Observer gain L0 (vertex z_min), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="-165.98"/>
    </ScalarVariable>
    <ScalarVariable name="L0[3,2]" valueReference="55" description="Observer gain L0 (vertex z_min), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="942.79"/>
    </ScalarVariable>
    <ScalarVariable name="L0[4,1]" valueReference="56" description="Observer gain L0 (vertex z_min), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="-4540.56"/>
    </ScalarVariable>
    <ScalarVariable name="L0[4,2]" valueReference="57" description="Observer gain L0 (vertex z_min), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="25778.87"/>
    </ScalarVariable>
    <ScalarVariable name="L0[5,1]" valueReference="58" description="Observer gain L0 (vertex z_min), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="-41922.1"/>
    </ScalarVariable>
    <ScalarVariable name="L0[5,2]" valueReference="59" description="Observer gain L0 (vertex z_min), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="237940.5"/>
    </ScalarVariable>
    <ScalarVariable name="L1[1,1]" valueReference="60" description="Observer gain L1 (vertex z_max), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="15.49"/>
    </ScalarVariable>
    <ScalarVariable name="L1[1,2]" valueReference="61" description="Observer gain L1 (vertex z_max), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="-64.53"/>
    </ScalarVariable>
    <ScalarVariable name="L1[2,1]" valueReference="62" description="Observer gain L1 (vertex z_max), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="117.67"/>
    </ScalarVariable>
    <ScalarVariable name="L1[2,2]" valueReference="63" description="Observer gain L1 (vertex z_max), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="175.71"/>
    </ScalarVariable>
    <ScalarVariable name="L1[3,1]" valueReference="64" description="Observer gain L1 (vertex z_max), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="804.13"/>
    </ScalarVariable>
    <ScalarVariable name="L1[3,2]" valueReference="65" description="Observer gain L1 (vertex z_max), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="942.79"/>
    </ScalarVariable>
    <ScalarVariable name="L1[4,1]" valueReference="66" description="Observer gain L1 (vertex z_max), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="21997.7"/>
    </ScalarVariable>
    <ScalarVariable name="L1[4,2]" valueReference="67" description="Observer gain L1 (vertex z_max), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="25778.87"/>
    </ScalarVariable>
    <ScalarVariable name="L1[5,1]" valueReference="68" description="Observer gain L1 (vertex z_max), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="203100.27"/>
    </ScalarVariable>
    <ScalarVariable name="L1[5,2]" valueReference="69" description="Observer gain L1 (vertex z_max), row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units; start: the paper&apos;s published gain" causality="parameter" variability="fixed">
      <Real start="237940.5"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies="1 2 3 4 5"/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies="3"/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="6" dependencies="1 2 3 4 5 11 12 13 14 15 16 17 18 19 20 23 26 27 28 29"/>
      <Unknown index="7" dependencies="23"/>
      <Unknown index="8" dependencies="3 16 17 18 19 20"/>
      <Unknown index="9" dependencies="21"/>
      <Unknown index="10" dependencies="22"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
