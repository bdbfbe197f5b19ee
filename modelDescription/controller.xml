<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="exo-cosim elbow controller" guid="{5d08cbcb-df0d-0dda-7720-65c55908becf}" description="LMI-based computed-torque controller with PDC feedback and a Takagi-Sugeno observer of the human torque for an elbow exoskeleton (Ibarra, Moussa, Lauber, ACC 2024, section IV)" author="exo-cosim contributors" version="0.1.0" generationTool="fmi2-slave 0.1.0" variableNamingConvention="structured">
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
    <SimpleType name="Time">
      <Real quantity="Time" unit="s"/>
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
      <Real declaredType="Angle" unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot" valueReference="1" description="Measured elbow angular velocity" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d_in" valueReference="2" description="Desired elbow angle, used when reference_from_inputs is true" causality="input" variability="continuous">
      <Real declaredType="Angle" unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d_dot_in" valueReference="3" description="Desired elbow angular velocity, used when reference_from_inputs is true" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d_ddot_in" valueReference="4" description="Desired elbow angular acceleration, used when reference_from_inputs is true" causality="input" variability="continuous">
      <Real declaredType="AngularAcceleration" unit="rad/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_robot" valueReference="10" description="Robot torque at the elbow, computed-torque law (24) with PDC feedback" causality="output" variability="continuous">
      <Real declaredType="Torque" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="tau_human_hat" valueReference="11" description="Human torque estimated by the Takagi-Sugeno observer" causality="output" variability="continuous">
      <Real declaredType="Torque" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d" valueReference="12" description="Desired elbow angle in use" causality="output" variability="continuous">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta_hat" valueReference="13" description="Elbow angle estimated by the observer" causality="output" variability="continuous">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot_hat" valueReference="14" description="Elbow angular velocity estimated by the observer" causality="output" variability="continuous">
      <Real declaredType="AngularVelocity" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="20" description="Nominal forearm mass of the controller model" causality="parameter" variability="fixed">
      <Real declaredType="Mass" unit="kg" start="1.53"/>
    </ScalarVariable>
    <ScalarVariable name="l" valueReference="21" description="Nominal distance from the elbow to the point mass" causality="parameter" variability="fixed">
      <Real declaredType="Length" unit="m" start="0.21"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="22" description="Gravitational acceleration of the controller model" causality="parameter" variability="fixed">
      <Real declaredType="Acceleration" unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="z_min" valueReference="23" description="Lower sector bound of the premise sin(theta)/theta (vertex 0)" causality="parameter" variability="fixed">
      <Real start="-0.217"/>
    </ScalarVariable>
    <ScalarVariable name="z_max" valueReference="24" description="Upper sector bound of the premise sin(theta)/theta (vertex 1)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="reference_amplitude" valueReference="25" description="Amplitude A of theta_d = A sin(w t + phi) + c" causality="parameter" variability="fixed">
      <Real declaredType="Angle" unit="rad" start="1.57"/>
    </ScalarVariable>
    <ScalarVariable name="reference_omega" valueReference="26" description="Angular frequency w of theta_d = A sin(w t + phi) + c (rad/s)" causality="parameter" variability="fixed">
      <Real declaredType="Frequency" unit="1/s" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="reference_phase" valueReference="27" description="Phase phi of theta_d = A sin(w t + phi) + c" causality="parameter" variability="fixed">
      <Real declaredType="Angle" unit="rad" start="4.71238898038469"/>
    </ScalarVariable>
    <ScalarVariable name="reference_offset" valueReference="28" description="Offset c of theta_d = A sin(w t + phi) + c" causality="parameter" variability="fixed">
      <Real declaredType="Angle" unit="rad" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="reference_from_inputs" valueReference="29" description="Take theta_d and its derivatives from the inputs theta_d_in, theta_d_dot_in, theta_d_ddot_in instead of the sine" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="theta_hat_start" valueReference="30" description="Initial observer estimate of the elbow angle" causality="parameter" variability="fixed">
      <Real declaredType="Angle" unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot_hat_start" valueReference="31" description="Initial observer estimate of the elbow angular velocity" causality="parameter" variability="fixed">
      <Real declaredType="AngularVelocity" unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_human_hat_start" valueReference="32" description="Initial observer estimate of the human torque" causality="parameter" variability="fixed">
      <Real declaredType="Torque" unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_human_dot_hat_start" valueReference="33" description="Initial observer estimate of the human torque&apos;s first derivative" causality="parameter" variability="fixed">
      <Real declaredType="TorqueRate" unit="N.m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_human_ddot_hat_start" valueReference="34" description="Initial observer estimate of the human torque&apos;s second derivative" causality="parameter" variability="fixed">
      <Real declaredType="TorqueAcceleration" unit="N.m/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="F0[1]" valueReference="40" description="PDC gain F0 in use on the tracking error e (vertex z_min): synthesized, or F0_user[1] when synthesize_gains is false" causality="calculatedParameter" variability="fixed">
      <Real declaredType="RotationalSpringConstant" unit="N.m/rad"/>
    </ScalarVariable>
    <ScalarVariable name="F0[2]" valueReference="41" description="PDC gain F0 in use on the tracking error rate e&apos; (vertex z_min): synthesized, or F0_user[2] when synthesize_gains is false" causality="calculatedParameter" variability="fixed">
      <Real declaredType="RotationalDampingConstant" unit="N.m.s/rad"/>
    </ScalarVariable>
    <ScalarVariable name="F1[1]" valueReference="42" description="PDC gain F1 in use on the tracking error e (vertex z_max): synthesized, or F1_user[1] when synthesize_gains is false" causality="calculatedParameter" variability="fixed">
      <Real declaredType="RotationalSpringConstant" unit="N.m/rad"/>
    </ScalarVariable>
    <ScalarVariable name="F1[2]" valueReference="43" description="PDC gain F1 in use on the tracking error rate e&apos; (vertex z_max): synthesized, or F1_user[2] when synthesize_gains is false" causality="calculatedParameter" variability="fixed">
      <Real declaredType="RotationalDampingConstant" unit="N.m.s/rad"/>
    </ScalarVariable>
    <ScalarVariable name="L0[1,1]" valueReference="50" description="Observer gain L0 in use (vertex z_min): synthesized, or L0_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L0[1,2]" valueReference="51" description="Observer gain L0 in use (vertex z_min): synthesized, or L0_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L0[2,1]" valueReference="52" description="Observer gain L0 in use (vertex z_min): synthesized, or L0_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L0[2,2]" valueReference="53" description="Observer gain L0 in use (vertex z_min): synthesized, or L0_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L0[3,1]" valueReference="54" description="Observer gain L0 in use (vertex z_min): synthesized, or L0_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L0[3,2]" valueReference="55" description="Observer gain L0 in use (vertex z_min): synthesized, or L0_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L0[4,1]" valueReference="56" description="Observer gain L0 in use (vertex z_min): synthesized, or L0_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L0[4,2]" valueReference="57" description="Observer gain L0 in use (vertex z_min): synthesized, or L0_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L0[5,1]" valueReference="58" description="Observer gain L0 in use (vertex z_min): synthesized, or L0_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L0[5,2]" valueReference="59" description="Observer gain L0 in use (vertex z_min): synthesized, or L0_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L1[1,1]" valueReference="60" description="Observer gain L1 in use (vertex z_max): synthesized, or L1_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L1[1,2]" valueReference="61" description="Observer gain L1 in use (vertex z_max): synthesized, or L1_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L1[2,1]" valueReference="62" description="Observer gain L1 in use (vertex z_max): synthesized, or L1_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L1[2,2]" valueReference="63" description="Observer gain L1 in use (vertex z_max): synthesized, or L1_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L1[3,1]" valueReference="64" description="Observer gain L1 in use (vertex z_max): synthesized, or L1_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L1[3,2]" valueReference="65" description="Observer gain L1 in use (vertex z_max): synthesized, or L1_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L1[4,1]" valueReference="66" description="Observer gain L1 in use (vertex z_max): synthesized, or L1_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L1[4,2]" valueReference="67" description="Observer gain L1 in use (vertex z_max): synthesized, or L1_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L1[5,1]" valueReference="68" description="Observer gain L1 in use (vertex z_max): synthesized, or L1_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="L1[5,2]" valueReference="69" description="Observer gain L1 in use (vertex z_max): synthesized, or L1_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="synthesize_gains" valueReference="70" description="Synthesize F0, F1, L0, L1 at initialization from m, l, g, z_min, z_max and the decay rates (LMIs (6)-(7) and (19)); false: use F0_user ... L1_user, checked by the same certificates" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="controller_decay_rate" valueReference="71" description="Decay rate requested from the controller synthesis (tracking error)" causality="parameter" variability="fixed">
      <Real declaredType="Frequency" unit="1/s" start="30"/>
    </ScalarVariable>
    <ScalarVariable name="observer_decay_rate" valueReference="72" description="Decay rate requested from the observer synthesis (estimation error)" causality="parameter" variability="fixed">
      <Real declaredType="Frequency" unit="1/s" start="15"/>
    </ScalarVariable>
    <ScalarVariable name="controller_decay_certified" valueReference="73" description="Largest tracking-error decay rate certified for F0, F1 by a common Lyapunov matrix (all vertex pairs, Tanaka relaxation); 0 if stability is not certified" causality="calculatedParameter" variability="fixed">
      <Real declaredType="Frequency" unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="observer_decay_certified" valueReference="74" description="Largest estimation-error decay rate certified for L0, L1 by a common Lyapunov matrix; 0 if stability is not certified; with coupled_observer_decay &gt; 0, the decay rate certified for the loop of law and observer at every corner of the ranges" causality="calculatedParameter" variability="fixed">
      <Real declaredType="Frequency" unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="max_certified_step" valueReference="75" description="Largest communication step for which the sampled-data loop (inputs held over the step) is stable at every vertex pair, searched in [1e-5, 1] s; 0 if none; a longer step is warned" causality="calculatedParameter" variability="fixed">
      <Real declaredType="Time" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="F0_user[1]" valueReference="80" description="User PDC gain F0 on the tracking error e (vertex z_min), used only when synthesize_gains is false" causality="parameter" variability="fixed">
      <Real declaredType="RotationalSpringConstant" unit="N.m/rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="F0_user[2]" valueReference="81" description="User PDC gain F0 on the tracking error rate e&apos; (vertex z_min), used only when synthesize_gains is false" causality="parameter" variability="fixed">
      <Real declaredType="RotationalDampingConstant" unit="N.m.s/rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="F1_user[1]" valueReference="82" description="User PDC gain F1 on the tracking error e (vertex z_max), used only when synthesize_gains is false" causality="parameter" variability="fixed">
      <Real declaredType="RotationalSpringConstant" unit="N.m/rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="F1_user[2]" valueReference="83" description="User PDC gain F1 on the tracking error rate e&apos; (vertex z_max), used only when synthesize_gains is false" causality="parameter" variability="fixed">
      <Real declaredType="RotationalDampingConstant" unit="N.m.s/rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L0_user[1,1]" valueReference="90" description="User observer gain L0 (vertex z_min), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L0_user[1,2]" valueReference="91" description="User observer gain L0 (vertex z_min), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L0_user[2,1]" valueReference="92" description="User observer gain L0 (vertex z_min), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L0_user[2,2]" valueReference="93" description="User observer gain L0 (vertex z_min), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L0_user[3,1]" valueReference="94" description="User observer gain L0 (vertex z_min), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L0_user[3,2]" valueReference="95" description="User observer gain L0 (vertex z_min), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L0_user[4,1]" valueReference="96" description="User observer gain L0 (vertex z_min), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L0_user[4,2]" valueReference="97" description="User observer gain L0 (vertex z_min), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L0_user[5,1]" valueReference="98" description="User observer gain L0 (vertex z_min), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L0_user[5,2]" valueReference="99" description="User observer gain L0 (vertex z_min), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L1_user[1,1]" valueReference="100" description="User observer gain L1 (vertex z_max), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L1_user[1,2]" valueReference="101" description="User observer gain L1 (vertex z_max), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L1_user[2,1]" valueReference="102" description="User observer gain L1 (vertex z_max), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L1_user[2,2]" valueReference="103" description="User observer gain L1 (vertex z_max), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L1_user[3,1]" valueReference="104" description="User observer gain L1 (vertex z_max), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L1_user[3,2]" valueReference="105" description="User observer gain L1 (vertex z_max), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L1_user[4,1]" valueReference="106" description="User observer gain L1 (vertex z_max), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L1_user[4,2]" valueReference="107" description="User observer gain L1 (vertex z_max), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L1_user[5,1]" valueReference="108" description="User observer gain L1 (vertex z_max), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="L1_user[5,2]" valueReference="109" description="User observer gain L1 (vertex z_max), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h&apos;, tau_h&apos;&apos;), column j = output error (theta, theta_dot), SI units" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d_dot" valueReference="110" description="Desired elbow angular velocity in use (for a patient FMU asked to make the movement)" causality="output" variability="continuous">
      <Real declaredType="AngularVelocity" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="assistance_mode" valueReference="120" description="0: the paper&apos;s law (24); 1: assist-as-needed (error band, assistance level adapted per cycle, trajectory adaptation; the gains are then synthesized over the levels [lambda_min, 1])" causality="parameter" variability="fixed">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="assistance_source" valueReference="121" description="What drives the assistance level in assist-as-needed: 0 the human-torque estimate against the needed torque and the error outside the band; 1 the error outside the band only (Emken et al. 2007, the baseline)" causality="parameter" variability="fixed">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="lambda_min" valueReference="122" description="Smallest assistance level, in (0, 1] (design choice; the controller LMIs are solved over [lambda_min, 1])" causality="parameter" variability="fixed">
      <Real start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="lambda_start" valueReference="123" description="Assistance level of the first cycle, in [lambda_min, 1] (full help to start: design choice)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="error_band" valueReference="124" description="Half-width of the error band (tunnel) inside which the feedback yields to the patient (design choice: wider than the healthy patient model&apos;s own tracking error, 0.115 rad RMS)" causality="parameter" variability="fixed">
      <Real declaredType="Angle" unit="rad" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="forgetting_factor" valueReference="125" description="Forgetting factor f per cycle of the assistance update (form of Emken et al. 2007; value a design choice), in [0, 1)" causality="parameter" variability="fixed">
      <Real start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="error_gain" valueReference="126" description="Gain g (per rad) of the assistance update on the cycle&apos;s RMS error outside the band (design choice)" causality="parameter" variability="fixed">
      <Real start="4"/>
    </ScalarVariable>
    <ScalarVariable name="amplitude_scale_min" valueReference="127" description="Therapist&apos;s bound: smallest amplitude scale of the built-in sine in assist-as-needed, in (0, 1] (1: amplitude not adapted)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="speed_scale_min" valueReference="128" description="Therapist&apos;s bound: smallest speed scale of the built-in sine in assist-as-needed, in (0, 1] (1: speed not adapted)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="F_lambda_min[1,1]" valueReference="130" description="Assist-as-needed: PDC gains at the level lambda_min, row k = vertex (z_min, z_max), column = (e, e&apos;); F0, F1 are those at full assistance and the law blends them linearly in the level; equal to F0, F1 when assistance_mode = 0" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="F_lambda_min[1,2]" valueReference="131" description="Assist-as-needed: PDC gains at the level lambda_min, row k = vertex (z_min, z_max), column = (e, e&apos;); F0, F1 are those at full assistance and the law blends them linearly in the level; equal to F0, F1 when assistance_mode = 0" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="F_lambda_min[2,1]" valueReference="132" description="Assist-as-needed: PDC gains at the level lambda_min, row k = vertex (z_min, z_max), column = (e, e&apos;); F0, F1 are those at full assistance and the law blends them linearly in the level; equal to F0, F1 when assistance_mode = 0" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="F_lambda_min[2,2]" valueReference="133" description="Assist-as-needed: PDC gains at the level lambda_min, row k = vertex (z_min, z_max), column = (e, e&apos;); F0, F1 are those at full assistance and the law blends them linearly in the level; equal to F0, F1 when assistance_mode = 0" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="assistance_level" valueReference="140" description="Assistance level lambda scaling the robot&apos;s torque (1 when assistance_mode = 0)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="required_torque" valueReference="141" description="Torque the desired movement needs in the controller&apos;s model, m l^2 theta_d&apos;&apos; + m g l sin(theta_d)" causality="output" variability="continuous">
      <Real declaredType="Torque" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="patient_capacity" valueReference="142" description="Assist-as-needed: the patient&apos;s estimated share of the needed torque over the last cycle, clamp(sum tau_human_hat required_torque / sum required_torque^2, 0, 1) (0 before the first cycle and when assistance_mode = 0)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="band_time_fraction" valueReference="143" description="Assist-as-needed: fraction of the time so far with |theta_d - theta| inside error_band (0 when assistance_mode = 0)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="cycle_tracking_rms" valueReference="144" description="Assist-as-needed: RMS of theta_d - theta over the last cycle" causality="output" variability="continuous">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="cycle_human_share" valueReference="145" description="Assist-as-needed: estimated human share of the work over the last cycle, sum |tau_human_hat| / (sum |tau_human_hat| + sum |tau_robot|)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="m_min" valueReference="150" description="Robust design: smallest forearm mass the gains must serve; 0 (default): m. With m_min = m_max = m and l_min = l_max = l, hinf_gamma = 0 and tau_max = 0 the design is the nominal one, bit for bit; otherwise the PDC gains are lmi::robust&apos;s, with the corners of (g/l, 1/(m l^2)) over the ranges as parameter vertices beside the premise vertices in Tanaka&apos;s relaxed LMIs (Tanaka and Wang 2001, robust stabilisation). m must lie in [m_min, m_max]" causality="parameter" variability="fixed">
      <Real declaredType="Mass" unit="kg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="m_max" valueReference="151" description="Robust design: largest forearm mass the gains must serve; 0 (default): m (see m_min)" causality="parameter" variability="fixed">
      <Real declaredType="Mass" unit="kg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="l_min" valueReference="152" description="Robust design: smallest elbow to centre-of-mass distance the gains must serve; 0 (default): l; l must lie in [l_min, l_max] (see m_min)" causality="parameter" variability="fixed">
      <Real declaredType="Length" unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="l_max" valueReference="153" description="Robust design: largest elbow to centre-of-mass distance the gains must serve; 0 (default): l (see m_min)" causality="parameter" variability="fixed">
      <Real declaredType="Length" unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="hinf_gamma" valueReference="154" description="Robust design: required bound (rad per N.m) on the L2 gain from the disturbance torque (torque-estimation error, model mismatch) to the angle error, certified over the ranges by the bounded real lemma in LMI form; 0 (default): minimised when tau_max &gt; 0 (bisection under the input bound), else not an objective (high gain makes it as small as wished) and only certified for the decay-rate design" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_max" valueReference="155" description="Actuator limit: |tau_robot| is saturated at tau_max (a warning, once, names the time it is first reached), and the design uses Tanaka and Wang&apos;s (2001) input-constraint LMIs: the PDC feedback stays within tau_max less feedforward_reserve on an invariant ellipsoid containing the box of initial errors (initial_error_max, initial_error_rate_max); 0 (default): no limit" causality="parameter" variability="fixed">
      <Real declaredType="Torque" unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="initial_error_max" valueReference="156" description="Input-bound design (tau_max &gt; 0): half-width of the box of initial angle errors |theta_d - theta| inside the certified region (design choice, elbow-lmi/examples/robust-elbow.toml)" causality="parameter" variability="fixed">
      <Real declaredType="Angle" unit="rad" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="initial_error_rate_max" valueReference="157" description="Input-bound design (tau_max &gt; 0): half-width of the box of initial velocity errors inside the certified region (design choice, elbow-lmi/examples/robust-elbow.toml)" causality="parameter" variability="fixed">
      <Real declaredType="AngularVelocity" unit="rad/s" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="feedforward_reserve" valueReference="158" description="Input-bound design (tau_max &gt; 0): the part of tau_max reserved for the feedforward m l^2 theta_d&apos;&apos; + m g l sin(theta_d) - tau_human_hat, the feedback getting the rest; 0 (default): the feedforward&apos;s peak over the built-in sine (the human-torque estimate not reserved); required (&gt; 0) with reference_from_inputs" causality="parameter" variability="fixed">
      <Real declaredType="Torque" unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="gamma_certified" valueReference="160" description="Robust design: L2 gain (rad per N.m) from the disturbance torque to the angle error certified for F0, F1 over the parameter ranges by the bounded real lemma (re-verified from its Lyapunov matrix); 0 when the design is the nominal one (no H-infinity certificate computed)" causality="output" variability="discrete">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="observer_output" valueReference="161" description="What the observer measures: 1 = angle and velocity (the paper&apos;s, default), 2 = angle only (the theta_dot input is not read; the law feeds back theta_dot_hat); 2 needs synthesize_gains and the nominal design" causality="parameter" variability="fixed">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="coupled_observer_decay" valueReference="162" description="Robust design: &gt; 0 designs the observer gains for the loop of the law and the nominal observer over the parameter ranges (lmi::coupled: under mismatch the torque estimate couples them, and the separation principle fails), which then decays at this rate at every corner, around rest; observer_decay_certified is that loop&apos;s certified rate. observer_decay_rate is then not used. 0 (default): the observer of LMI (19) at observer_decay_rate, the nominal model&apos;s. Needs the robust design (ranges wider than m, l)" causality="parameter" variability="fixed">
      <Real declaredType="Frequency" unit="1/s" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies="1 2 3 4 5"/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies="3"/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="80" dependencies="4"/>
      <Unknown index="94"/>
      <Unknown index="95" dependencies="3 5"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="109"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="6" dependencies="1 2 3 4 5 11 12 13 14 15 16 17 18 19 20 23 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 81 82 83 84 85 86 87 88 89 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="7" dependencies="23"/>
      <Unknown index="8" dependencies="3 16 17 18 19 20"/>
      <Unknown index="9" dependencies="21"/>
      <Unknown index="10" dependencies="22"/>
      <Unknown index="26" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="27" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="28" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="29" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="30" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="31" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="32" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="33" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="34" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="35" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="36" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="37" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="38" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="39" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="40" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="41" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="42" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="43" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="44" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="45" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="46" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="47" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="48" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="49" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="53" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="54" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="55" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="80" dependencies="4 16 17 18 19 20"/>
      <Unknown index="90" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 81 83 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="91" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 81 83 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="92" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 81 83 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="93" dependencies="11 12 13 14 15 50 51 52 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 81 83 100 101 102 103 104 105 106 107 108 111"/>
      <Unknown index="94"/>
      <Unknown index="95" dependencies="3 5 11 12 13 16 17 18 19 20"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="109"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
