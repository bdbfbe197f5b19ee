<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="exo-cosim elbow arm" guid="{cd7dd01f-cd1f-e1b0-d536-07eab70b63a9}" description="Forearm about the elbow driven by the robot torque: OpenSim&apos;s arm26 with six Thelen 2003 muscles driven by excitations (default, the plant of Ibarra, Moussa, Lauber, ACC 2024), or the point mass of their eq. 23 with a parametric human torque (model = 2)" author="exo-cosim contributors" version="0.1.0" generationTool="fmi2-slave 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="arm" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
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
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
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
    <SimpleType name="Force">
      <Real quantity="Force" unit="N"/>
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
    <SimpleType name="MomentOfInertia">
      <Real quantity="MomentOfInertia" unit="kg.m2"/>
    </SimpleType>
    <SimpleType name="Time">
      <Real quantity="Time" unit="s"/>
    </SimpleType>
    <SimpleType name="Torque">
      <Real quantity="Torque" unit="N.m"/>
    </SimpleType>
    <SimpleType name="Velocity">
      <Real quantity="Velocity" unit="m/s"/>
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
    <ScalarVariable name="tau_robot" valueReference="0" description="Robot (exoskeleton) torque at the elbow, positive flexes, held over each step" causality="input" variability="continuous">
      <Real declaredType="Torque" unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="excitation.TRIlong" valueReference="1" description="Neural excitation u of TRIlong in [0, 1], held over each step (arm26 only)" causality="input" variability="continuous">
      <Real start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="excitation.TRIlat" valueReference="2" description="Neural excitation u of TRIlat in [0, 1], held over each step (arm26 only)" causality="input" variability="continuous">
      <Real start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="excitation.TRImed" valueReference="3" description="Neural excitation u of TRImed in [0, 1], held over each step (arm26 only)" causality="input" variability="continuous">
      <Real start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="excitation.BIClong" valueReference="4" description="Neural excitation u of BIClong in [0, 1], held over each step (arm26 only)" causality="input" variability="continuous">
      <Real start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="excitation.BICshort" valueReference="5" description="Neural excitation u of BICshort in [0, 1], held over each step (arm26 only)" causality="input" variability="continuous">
      <Real start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="excitation.BRA" valueReference="6" description="Neural excitation u of BRA in [0, 1], held over each step (arm26 only)" causality="input" variability="continuous">
      <Real start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="10" description="Elbow angle (r_elbow_flex; not clamped to its nominal range 0..2.269 rad)" causality="output" variability="continuous">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot" valueReference="11" description="Elbow angular velocity" causality="output" variability="continuous">
      <Real declaredType="AngularVelocity" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="tau_human" valueReference="12" description="Torque the human applies at the elbow (arm26: the net muscle moment sum r F_T)" causality="output" variability="continuous">
      <Real declaredType="Torque" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="inertia" valueReference="20" description="Point mass only (model = 2): forearm inertia about the elbow I (default: arm26&apos;s forearm)" causality="parameter" variability="fixed">
      <Real declaredType="MomentOfInertia" unit="kg.m2" start="0.0705"/>
    </ScalarVariable>
    <ScalarVariable name="gravity_torque" valueReference="21" description="Point mass only (model = 2): peak gravity torque G of I theta&apos;&apos; = tau_robot + tau_human - G sin(theta) (default: arm26&apos;s forearm)" causality="parameter" variability="fixed">
      <Real declaredType="Torque" unit="N.m" start="2.727"/>
    </ScalarVariable>
    <ScalarVariable name="theta_start" valueReference="22" description="Elbow angle at the start time" causality="parameter" variability="fixed">
      <Real declaredType="Angle" unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot_start" valueReference="23" description="Elbow angular velocity at the start time" causality="parameter" variability="fixed">
      <Real declaredType="AngularVelocity" unit="rad/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="model" valueReference="24" description="Plant: 1 = arm26 muscle plant (the paper&apos;s, default), 2 = point-mass elbow of eq. 23 (theory tests)" causality="parameter" variability="fixed">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="human_amplitude[1]" valueReference="30" description="Point mass only (model = 2): amplitudes a_k of tau_human = a_1 sin(w_1 t + p_1) + a_2 sin(w_2 t + p_2)" causality="parameter" variability="fixed">
      <Real declaredType="Torque" unit="N.m" start="1.2"/>
    </ScalarVariable>
    <ScalarVariable name="human_amplitude[2]" valueReference="31" description="Point mass only (model = 2): amplitudes a_k of tau_human = a_1 sin(w_1 t + p_1) + a_2 sin(w_2 t + p_2)" causality="parameter" variability="fixed">
      <Real declaredType="Torque" unit="N.m" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="human_omega[1]" valueReference="32" description="Point mass only (model = 2): angular frequencies w_k of the human torque terms (rad/s)" causality="parameter" variability="fixed">
      <Real declaredType="Frequency" unit="1/s" start="0.9"/>
    </ScalarVariable>
    <ScalarVariable name="human_omega[2]" valueReference="33" description="Point mass only (model = 2): angular frequencies w_k of the human torque terms (rad/s)" causality="parameter" variability="fixed">
      <Real declaredType="Frequency" unit="1/s" start="2.3"/>
    </ScalarVariable>
    <ScalarVariable name="human_phase[1]" valueReference="34" description="Point mass only (model = 2): phases p_k of the human torque terms" causality="parameter" variability="fixed">
      <Real declaredType="Angle" unit="rad" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="human_phase[2]" valueReference="35" description="Point mass only (model = 2): phases p_k of the human torque terms" causality="parameter" variability="fixed">
      <Real declaredType="Angle" unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="activation.TRIlong" valueReference="40" description="Activation a of TRIlong (state of its first-order activation dynamics; arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="activation.TRIlat" valueReference="41" description="Activation a of TRIlat (state of its first-order activation dynamics; arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="activation.TRImed" valueReference="42" description="Activation a of TRImed (state of its first-order activation dynamics; arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="activation.BIClong" valueReference="43" description="Activation a of BIClong (state of its first-order activation dynamics; arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="activation.BICshort" valueReference="44" description="Activation a of BICshort (state of its first-order activation dynamics; arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="activation.BRA" valueReference="45" description="Activation a of BRA (state of its first-order activation dynamics; arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="fiber_length.TRIlong" valueReference="50" description="Fibre length l_M of TRIlong (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="fiber_length.TRIlat" valueReference="51" description="Fibre length l_M of TRIlat (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="fiber_length.TRImed" valueReference="52" description="Fibre length l_M of TRImed (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="fiber_length.BIClong" valueReference="53" description="Fibre length l_M of BIClong (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="fiber_length.BICshort" valueReference="54" description="Fibre length l_M of BICshort (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="fiber_length.BRA" valueReference="55" description="Fibre length l_M of BRA (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="tendon_force.TRIlong" valueReference="60" description="Tendon force F_T of TRIlong (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="tendon_force.TRIlat" valueReference="61" description="Tendon force F_T of TRIlat (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="tendon_force.TRImed" valueReference="62" description="Tendon force F_T of TRImed (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="tendon_force.BIClong" valueReference="63" description="Tendon force F_T of BIClong (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="tendon_force.BICshort" valueReference="64" description="Tendon force F_T of BICshort (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="tendon_force.BRA" valueReference="65" description="Tendon force F_T of BRA (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="moment_arm.TRIlong" valueReference="70" description="Moment arm r of TRIlong about r_elbow_flex, positive for a flexor (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="moment_arm.TRIlat" valueReference="71" description="Moment arm r of TRIlat about r_elbow_flex, positive for a flexor (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="moment_arm.TRImed" valueReference="72" description="Moment arm r of TRImed about r_elbow_flex, positive for a flexor (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="moment_arm.BIClong" valueReference="73" description="Moment arm r of BIClong about r_elbow_flex, positive for a flexor (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="moment_arm.BICshort" valueReference="74" description="Moment arm r of BICshort about r_elbow_flex, positive for a flexor (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="moment_arm.BRA" valueReference="75" description="Moment arm r of BRA about r_elbow_flex, positive for a flexor (arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="fiber_velocity.TRIlong" valueReference="80" description="Fibre velocity l_M&apos; of TRIlong, lengthening positive (what the spindles sense; arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="fiber_velocity.TRIlat" valueReference="81" description="Fibre velocity l_M&apos; of TRIlat, lengthening positive (what the spindles sense; arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="fiber_velocity.TRImed" valueReference="82" description="Fibre velocity l_M&apos; of TRImed, lengthening positive (what the spindles sense; arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="fiber_velocity.BIClong" valueReference="83" description="Fibre velocity l_M&apos; of BIClong, lengthening positive (what the spindles sense; arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="fiber_velocity.BICshort" valueReference="84" description="Fibre velocity l_M&apos; of BICshort, lengthening positive (what the spindles sense; arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="fiber_velocity.BRA" valueReference="85" description="Fibre velocity l_M&apos; of BRA, lengthening positive (what the spindles sense; arm26 only, 0 for the point mass)" causality="output" variability="continuous">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="strength.TRIlong" valueReference="90" description="Scale of the maximal isometric force of TRIlong (atrophy; 1: arm26&apos;s; arm26 only)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="strength.TRIlat" valueReference="91" description="Scale of the maximal isometric force of TRIlat (atrophy; 1: arm26&apos;s; arm26 only)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="strength.TRImed" valueReference="92" description="Scale of the maximal isometric force of TRImed (atrophy; 1: arm26&apos;s; arm26 only)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="strength.BIClong" valueReference="93" description="Scale of the maximal isometric force of BIClong (atrophy; 1: arm26&apos;s; arm26 only)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="strength.BICshort" valueReference="94" description="Scale of the maximal isometric force of BICshort (atrophy; 1: arm26&apos;s; arm26 only)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="strength.BRA" valueReference="95" description="Scale of the maximal isometric force of BRA (atrophy; 1: arm26&apos;s; arm26 only)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="hand_load_mass" valueReference="100" description="Point mass held in the hand, at the forearm&apos;s end (arm26&apos;s marker r_radius_styloid; arm26 only)" causality="parameter" variability="fixed">
      <Real declaredType="Mass" unit="kg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_measured" valueReference="110" description="Elbow angle as the encoder reads it: theta quantised to encoder_counts per revolution, plus angle_noise (the true theta with the defaults)" causality="output" variability="continuous">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot_measured" valueReference="111" description="Elbow velocity without a tachometer: the difference of two readings of theta_measured, low-pass filtered with time constant velocity_filter (the true theta_dot with the defaults)" causality="output" variability="continuous">
      <Real declaredType="AngularVelocity" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="encoder_counts" valueReference="112" description="Encoder resolution, counts per revolution (0: an ideal angle, no quantisation)" causality="parameter" variability="fixed">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="angle_noise" valueReference="113" description="Standard deviation of the white noise added to each angle reading (0: none)" causality="parameter" variability="fixed">
      <Real declaredType="Angle" unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="velocity_filter" valueReference="114" description="Time constant of the first-order filter of the measured velocity (0: the raw difference of two readings; unused by the ideal sensor)" causality="parameter" variability="fixed">
      <Real declaredType="Time" unit="s" start="0.005"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="115" description="Seed of the sensor noise generator (SplitMix64): the same seed gives the same run bit for bit" causality="parameter" variability="fixed">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="path_geometry" valueReference="120" description="arm26 only: 1 = every muscle path computed exactly at each evaluation (OpenSim&apos;s algorithm), 2 = lengths and moment arms from a Chebyshev table of the exact paths within 1e-13 m, exact where it does not answer (default: the same runs to 3e-15 rad, less than half the instructions per step)" causality="parameter" variability="fixed">
      <Integer start="2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies="2 3 4 5 6 7"/>
      <Unknown index="22" dependencies="2"/>
      <Unknown index="23" dependencies="3"/>
      <Unknown index="24" dependencies="4"/>
      <Unknown index="25" dependencies="5"/>
      <Unknown index="26" dependencies="6"/>
      <Unknown index="27" dependencies="7"/>
      <Unknown index="28" dependencies="2"/>
      <Unknown index="29" dependencies="3"/>
      <Unknown index="30" dependencies="4"/>
      <Unknown index="31" dependencies="5"/>
      <Unknown index="32" dependencies="6"/>
      <Unknown index="33" dependencies="7"/>
      <Unknown index="34" dependencies="2"/>
      <Unknown index="35" dependencies="3"/>
      <Unknown index="36" dependencies="4"/>
      <Unknown index="37" dependencies="5"/>
      <Unknown index="38" dependencies="6"/>
      <Unknown index="39" dependencies="7"/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies="2"/>
      <Unknown index="47" dependencies="3"/>
      <Unknown index="48" dependencies="4"/>
      <Unknown index="49" dependencies="5"/>
      <Unknown index="50" dependencies="6"/>
      <Unknown index="51" dependencies="7"/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="8" dependencies="13"/>
      <Unknown index="9" dependencies="14"/>
      <Unknown index="10" dependencies="2 3 4 5 6 7 13 14 15 16 17 18 19 20 21"/>
      <Unknown index="22" dependencies="2 15"/>
      <Unknown index="23" dependencies="3 15"/>
      <Unknown index="24" dependencies="4 15"/>
      <Unknown index="25" dependencies="5 15"/>
      <Unknown index="26" dependencies="6 15"/>
      <Unknown index="27" dependencies="7 15"/>
      <Unknown index="28" dependencies="2 13 14 15"/>
      <Unknown index="29" dependencies="3 13 14 15"/>
      <Unknown index="30" dependencies="4 13 14 15"/>
      <Unknown index="31" dependencies="5 13 14 15"/>
      <Unknown index="32" dependencies="6 13 14 15"/>
      <Unknown index="33" dependencies="7 13 14 15"/>
      <Unknown index="34" dependencies="2 13 14 15"/>
      <Unknown index="35" dependencies="3 13 14 15"/>
      <Unknown index="36" dependencies="4 13 14 15"/>
      <Unknown index="37" dependencies="5 13 14 15"/>
      <Unknown index="38" dependencies="6 13 14 15"/>
      <Unknown index="39" dependencies="7 13 14 15"/>
      <Unknown index="40" dependencies="13 15"/>
      <Unknown index="41" dependencies="13 15"/>
      <Unknown index="42" dependencies="13 15"/>
      <Unknown index="43" dependencies="13 15"/>
      <Unknown index="44" dependencies="13 15"/>
      <Unknown index="45" dependencies="13 15"/>
      <Unknown index="46" dependencies="2 13 14 15"/>
      <Unknown index="47" dependencies="3 13 14 15"/>
      <Unknown index="48" dependencies="4 13 14 15"/>
      <Unknown index="49" dependencies="5 13 14 15"/>
      <Unknown index="50" dependencies="6 13 14 15"/>
      <Unknown index="51" dependencies="7 13 14 15"/>
      <Unknown index="59" dependencies="13 61 62 64"/>
      <Unknown index="60" dependencies="14"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
