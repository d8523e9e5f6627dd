<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="VbsHull" instantiationToken="{c028b1e6-2c55-45b1-6698-75e3bf7069ca}" description="The notional VBS vehicle&apos;s body alone: longitudinal 3-DOF dynamics (the VBS repository&apos;s docs/model.md, section 7) with the two tanks&apos; water masses as inputs and each tank&apos;s depth as outputs." generationTool="vbs-fmu 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="VbsHull" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="true" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="true" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Model events: pump start and stop, stall, empty tank, warnings of the model&apos;s validity"/>
    <Category name="logStatusWarning" description="Calls that return a warning (fmi2Warning, fmi3Warning)"/>
    <Category name="logStatusError" description="Calls that return an error (fmi2Error, fmi3Error; always passed to the logger)"/>
    <Category name="logAll" description="Everything, including each call"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="60.0" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="fore.water_mass" valueReference="0" causality="input" variability="continuous" description="Water mass in the fore tank (from its actuator)" unit="kg" min="0.0" start="0.1"/>
    <Float64 name="aft.water_mass" valueReference="1" causality="input" variability="continuous" description="Water mass in the aft tank (from its actuator)" unit="kg" min="0.0" start="0.1"/>
    <Float64 name="x" valueReference="2" causality="output" variability="continuous" description="Horizontal position X (earth frame)" unit="m"/>
    <Float64 name="depth" valueReference="3" causality="output" variability="continuous" description="Depth Z of the centre of buoyancy (earth frame, down)" unit="m"/>
    <Float64 name="pitch" valueReference="4" causality="output" variability="continuous" description="Pitch angle theta, nose up &gt; 0" unit="rad" displayUnit="deg"/>
    <Float64 name="u" valueReference="5" causality="output" variability="continuous" description="Surge velocity (body frame)" unit="m/s"/>
    <Float64 name="w" valueReference="6" causality="output" variability="continuous" description="Heave velocity (body frame, down)" unit="m/s"/>
    <Float64 name="q" valueReference="7" causality="output" variability="continuous" description="Pitch rate" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="xg" valueReference="8" causality="output" variability="continuous" description="Centre of gravity forward of the centre of buoyancy" unit="m"/>
    <Float64 name="zg" valueReference="9" causality="output" variability="continuous" description="Centre of gravity below the centre of buoyancy" unit="m"/>
    <Float64 name="heave_velocity" valueReference="10" causality="output" variability="continuous" description="dZ/dt in the earth frame" unit="m/s"/>
    <Float64 name="fore.depth" valueReference="11" causality="output" variability="continuous" description="Depth of the fore tank (to its actuator)" unit="m"/>
    <Float64 name="aft.depth" valueReference="12" causality="output" variability="continuous" description="Depth of the aft tank (to its actuator)" unit="m"/>
    <Float64 name="initial_depth" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="Initial depth of the centre of buoyancy" unit="m" start="5.0"/>
    <Float64 name="initial_pitch" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="Initial pitch (ignored while trim_initial_pitch is true)" unit="rad" displayUnit="deg" start="0.0"/>
    <Boolean name="trim_initial_pitch" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="Start at the static pitch of the initial water (initial_pitch ignored)" start="true"/>
    <Boolean name="initial_floating" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="Start at rest floating at the surface, at the stable floating equilibrium of the initial water (initial_depth, initial_pitch and trim_initial_pitch ignored)" start="false"/>
    <Float64 name="initial_fore_water_mass" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="Water mass in the fore tank for the initial trim, and the input&apos;s value until set" unit="kg" min="0.0" start="0.1"/>
    <Float64 name="initial_aft_water_mass" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="Water mass in the aft tank for the initial trim, and the input&apos;s value until set" unit="kg" min="0.0" start="0.1"/>
    <Float64 name="rho" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="Water density" unit="kg/m3" min="5e-324" start="1000.0"/>
    <Float64 name="g" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration" unit="m/s2" min="5e-324" start="9.81"/>
    <Float64 name="hull.length" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="Hull length l" unit="m" min="5e-324" start="0.68"/>
    <Float64 name="hull.width" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="Hull width d" unit="m" min="5e-324" start="0.1"/>
    <Float64 name="hull.centre_x" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="Hull centre from the aft end" unit="m" start="0.34"/>
    <Float64 name="hull.axial_drag_coefficient" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="Axial drag coefficient CA0" min="0.0" start="0.25"/>
    <Float64 name="hull.crossflow_drag_coefficient" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="Crossflow drag coefficient Cdn = CDq" min="0.0" start="1.2"/>
    <Float64 name="vehicle.tank_fore.mass" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): dry mass" unit="kg" min="0.0" start="0.065"/>
    <Float64 name="vehicle.tank_fore.buoyancy" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): buoyancy" unit="N" min="0.0" start="2.45"/>
    <Float64 name="vehicle.tank_fore.x" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): position forward from the aft end of the hull" unit="m" start="0.595"/>
    <Float64 name="vehicle.tank_fore.z" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): position down from the hull axis" unit="m" start="0.0"/>
    <Float64 name="vehicle.tank_aft.mass" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): dry mass" unit="kg" min="0.0" start="0.065"/>
    <Float64 name="vehicle.tank_aft.buoyancy" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): buoyancy" unit="N" min="0.0" start="2.45"/>
    <Float64 name="vehicle.tank_aft.x" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): position forward from the aft end of the hull" unit="m" start="0.085"/>
    <Float64 name="vehicle.tank_aft.z" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): position down from the hull axis" unit="m" start="0.0"/>
    <Float64 name="vehicle.pump_fore.mass" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: dry mass" unit="kg" min="0.0" start="0.38"/>
    <Float64 name="vehicle.pump_fore.buoyancy" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: buoyancy" unit="N" min="0.0" start="1.02"/>
    <Float64 name="vehicle.pump_fore.x" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: position forward from the aft end of the hull" unit="m" start="0.49"/>
    <Float64 name="vehicle.pump_fore.z" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: position down from the hull axis" unit="m" start="0.015"/>
    <Float64 name="vehicle.pump_aft.mass" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: dry mass" unit="kg" min="0.0" start="0.38"/>
    <Float64 name="vehicle.pump_aft.buoyancy" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: buoyancy" unit="N" min="0.0" start="1.02"/>
    <Float64 name="vehicle.pump_aft.x" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: position forward from the aft end of the hull" unit="m" start="0.19"/>
    <Float64 name="vehicle.pump_aft.z" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: position down from the hull axis" unit="m" start="0.015"/>
    <Float64 name="vehicle.electronics.mass" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="Component electronics: dry mass" unit="kg" min="0.0" start="0.65"/>
    <Float64 name="vehicle.electronics.buoyancy" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="Component electronics: buoyancy" unit="N" min="0.0" start="10.3"/>
    <Float64 name="vehicle.electronics.x" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="Component electronics: position forward from the aft end of the hull" unit="m" start="0.34"/>
    <Float64 name="vehicle.electronics.z" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="Component electronics: position down from the hull axis" unit="m" start="-0.015"/>
    <Float64 name="vehicle.keel.mass" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="Component keel: dry mass" unit="kg" min="0.0" start="0.01907"/>
    <Float64 name="vehicle.keel.buoyancy" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="Component keel: buoyancy" unit="N" min="0.0" start="0.0165"/>
    <Float64 name="vehicle.keel.x" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="Component keel: position forward from the aft end of the hull" unit="m" start="0.4549"/>
    <Float64 name="vehicle.keel.z" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="Component keel: position down from the hull axis" unit="m" start="0.04"/>
    <Float64 name="time" valueReference="50" causality="independent" variability="continuous" description="Simulation time (the FMU&apos;s time: the end of the last step)" unit="s"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2"/>
    <Output valueReference="3"/>
    <Output valueReference="4"/>
    <Output valueReference="5"/>
    <Output valueReference="6"/>
    <Output valueReference="7"/>
    <Output valueReference="8"/>
    <Output valueReference="9"/>
    <Output valueReference="10"/>
    <Output valueReference="11"/>
    <Output valueReference="12"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
  </ModelStructure>
</fmiModelDescription>
