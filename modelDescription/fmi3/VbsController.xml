<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="VbsController" instantiationToken="{406b6f86-866a-71ea-5ef1-e55ea54a8d27}" description="Depth and pitch hold with the VBS alone (the VBS repository&apos;s docs/model.md, section 13): measured depth, pitch, pitch rate and pump current and the setpoints in; the pump voltages, vent ratios and selector out, each named as the VbsVehicle input it drives. Sampled every period; designed from its parameters." generationTool="vbs-fmu 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="VbsController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="true" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="true" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
      <DisplayUnit name="ml" factor="1000000.0"/>
    </Unit>
    <Unit name="m3/rev">
      <BaseUnit m="3" rad="-1" factor="0.15915494309189535"/>
      <DisplayUnit name="ml/rev" factor="1000000.0"/>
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
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="bar" factor="1e-5"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="Ohm">
      <BaseUnit kg="1" m="2" s="-3" A="-2"/>
    </Unit>
    <Unit name="H">
      <BaseUnit kg="1" m="2" s="-2" A="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m/A">
      <BaseUnit kg="1" m="2" s="-2" A="-1"/>
    </Unit>
    <Unit name="V.s/rad">
      <BaseUnit kg="1" m="2" s="-2" A="-1" rad="-1"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Model events: pump start and stop, stall, empty tank, warnings of the model&apos;s validity"/>
    <Category name="logStatusWarning" description="Calls that return a warning (fmi2Warning, fmi3Warning)"/>
    <Category name="logStatusError" description="Calls that return an error (fmi2Error, fmi3Error; always passed to the logger)"/>
    <Category name="logAll" description="Everything, including each call"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="60.0" stepSize="0.05"/>
  <ModelVariables>
    <Float64 name="depth" valueReference="0" causality="input" variability="continuous" description="Measured depth of the centre of buoyancy (VbsVehicle&apos;s depth; read as the pressure sensor reads it: 0 above the surface)" unit="m" start="0.0"/>
    <Float64 name="pitch" valueReference="1" causality="input" variability="continuous" description="Measured pitch, nose up &gt; 0 (VbsVehicle&apos;s pitch)" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="q" valueReference="2" causality="input" variability="continuous" description="Measured pitch rate (VbsVehicle&apos;s q)" unit="rad/s" displayUnit="deg/s" start="0.0"/>
    <Float64 name="fore.current" valueReference="3" causality="input" variability="continuous" description="Measured current of the fore pump (VbsVehicle&apos;s fore.current; with a shared pump the current is attributed to the tank it feeds: the two are summed)" unit="A" start="0.0"/>
    <Float64 name="aft.current" valueReference="4" causality="input" variability="continuous" description="Measured current of the aft pump (VbsVehicle&apos;s aft.current)" unit="A" start="0.0"/>
    <Float64 name="depth_setpoint" valueReference="5" causality="input" variability="continuous" description="The depth to hold (of the centre of buoyancy)" unit="m" start="0.0"/>
    <Float64 name="pitch_setpoint" valueReference="6" causality="input" variability="continuous" description="The pitch to hold" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="fore.voltage" valueReference="7" causality="output" variability="continuous" description="Command: the fore pump&apos;s voltage (with a shared pump: the pump&apos;s, on the tank it feeds, 0 on the other); to VbsVehicle&apos;s fore.voltage" unit="V"/>
    <Float64 name="fore.vent_ratio" valueReference="8" causality="output" variability="continuous" description="Command: the fore vent&apos;s area ratio (0 closed … vent_ratio_max); to VbsVehicle&apos;s fore.vent_ratio" min="0.0" max="1.0"/>
    <Float64 name="aft.voltage" valueReference="9" causality="output" variability="continuous" description="Command: the aft pump&apos;s voltage (with a shared pump: the pump&apos;s, on the tank it feeds, 0 on the other); to VbsVehicle&apos;s aft.voltage" unit="V"/>
    <Float64 name="aft.vent_ratio" valueReference="10" causality="output" variability="continuous" description="Command: the aft vent&apos;s area ratio (0 closed … vent_ratio_max); to VbsVehicle&apos;s aft.vent_ratio" min="0.0" max="1.0"/>
    <Int32 name="selector" valueReference="11" causality="output" variability="discrete" description="Command: the tank the shared pump feeds, 1 fore, 0 aft (it moves only while the pump is off); to VbsVehicle&apos;s selector" min="0" max="1"/>
    <Float64 name="estimated_depth" valueReference="12" causality="output" variability="continuous" description="The observer&apos;s depth" unit="m"/>
    <Float64 name="estimated_descent_rate" valueReference="13" causality="output" variability="continuous" description="The observer&apos;s descent rate (down &gt; 0)" unit="m/s"/>
    <Float64 name="estimated_buoyancy" valueReference="14" causality="output" variability="continuous" description="The observer&apos;s unmodelled net buoyancy beta (up &gt; 0)" unit="N"/>
    <Float64 name="estimated_pitch" valueReference="15" causality="output" variability="continuous" description="The observer&apos;s pitch" unit="rad" displayUnit="deg"/>
    <Float64 name="estimated_moment" valueReference="16" causality="output" variability="continuous" description="The observer&apos;s unmodelled pitch moment mu" unit="N.m"/>
    <Float64 name="fore.estimated_water" valueReference="17" causality="output" variability="continuous" description="The observer&apos;s water in the fore tank" unit="m3" displayUnit="ml"/>
    <Float64 name="aft.estimated_water" valueReference="18" causality="output" variability="continuous" description="The observer&apos;s water in the aft tank" unit="m3" displayUnit="ml"/>
    <Float64 name="fore.water_target" valueReference="19" causality="output" variability="continuous" description="The law&apos;s water target for the fore tank" unit="m3" displayUnit="ml"/>
    <Float64 name="aft.water_target" valueReference="20" causality="output" variability="continuous" description="The law&apos;s water target for the aft tank" unit="m3" displayUnit="ml"/>
    <Float64 name="depth_reference" valueReference="21" causality="output" variability="continuous" description="The law&apos;s depth reference (law vbs)" unit="m"/>
    <Float64 name="pitch_reference" valueReference="22" causality="output" variability="continuous" description="The law&apos;s pitch reference (law vbs)" unit="rad" displayUnit="deg"/>
    <Float64 name="period" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="The control period: the controller steps at k x period from the start (vbs simulate&apos;s: 0.05 s, 20 Hz)" unit="s" min="0.001" max="1.0" start="0.05"/>
    <Float64 name="depth_sample_period" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="How often the depth is measured, rounded to whole periods (the pool vehicle&apos;s telemetry: 10 Hz)" unit="s" min="5e-324" start="0.1"/>
    <Float64 name="attitude_sample_period" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="How often pitch and pitch rate are measured, rounded to whole periods (20 Hz)" unit="s" min="5e-324" start="0.05"/>
    <Int32 name="law" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="The law: 0 the project&apos;s (the model-based cascade with its observer and energy-aware servo), 1 the plain PID baseline (docs/model.md section 13)" min="0" max="1" start="0"/>
    <Boolean name="shared_pump" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="One pump for both tanks behind a selector valve (as VbsVehicle&apos;s shared_pump); false: a pump per tank" start="false"/>
    <Float64 name="fore.initial_fill" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="The fore tank&apos;s fill at the start, as the controller assumes it (VbsVehicle&apos;s fore.initial_fill)" min="0.0" max="0.9999999999999999" start="0.4"/>
    <Float64 name="aft.initial_fill" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="The aft tank&apos;s fill at the start, as the controller assumes it (VbsVehicle&apos;s aft.initial_fill)" min="0.0" max="0.9999999999999999" start="0.4"/>
    <Float64 name="tank_volume" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="Tank volume Vt" unit="m3" displayUnit="ml" min="5e-324" start="0.00025"/>
    <Float64 name="tank_area" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="Tank cross-section At (vent nozzle inlet)" unit="m2" min="5e-324" start="0.00302"/>
    <Float64 name="precharge" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="Captive-air precharge Pg0 (absolute); wins over eq. 3" unit="Pa" displayUnit="bar" min="5e-324" start="435187.5"/>
    <Float64 name="pressure_limit" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="Tank pressure rating Pg,f (absolute)" unit="Pa" displayUnit="bar" min="5e-324" start="2500000.0"/>
    <Float64 name="nominal_voltage" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="Nominal motor voltage (default of the analyses)" unit="V" min="5e-324" start="18.0"/>
    <Float64 name="tubing_area" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="Tubing cross-section Ap (pump outlet)" unit="m2" min="5e-324" start="5.7e-6"/>
    <Float64 name="nozzle_efficiency" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="Vent nozzle efficiency eta" min="5e-324" max="1.0" start="0.9"/>
    <Float64 name="vent_ratio_max" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="Vent area ratio Av/At of the fully open valve" min="0.0" max="0.9999999999999999" start="0.0003"/>
    <Float64 name="pump_displacement" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="Pump displacement delta per revolution" unit="m3/rev" displayUnit="ml/rev" min="5e-324" start="7e-8"/>
    <Float64 name="volumetric_efficiency" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="Pump volumetric efficiency mu" min="5e-324" max="1.0" start="1.0"/>
    <Float64 name="motor_torque_constant" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="Motor torque constant Ke" unit="N.m/A" min="5e-324" start="0.01772"/>
    <Float64 name="motor_speed_constant" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="Motor speed (back-EMF) constant Kb" unit="V.s/rad" min="5e-324" start="0.01772"/>
    <Float64 name="motor_resistance" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="Motor resistance R" unit="Ohm" min="5e-324" start="13.8"/>
    <Float64 name="motor_inductance" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="Motor inductance L" unit="H" min="5e-324" start="0.00089"/>
    <Float64 name="inertia" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="Motor and pump inertia J" unit="kg.m2" min="5e-324" start="8.4e-7"/>
    <Float64 name="viscous_damping" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="Motor viscous damping Bv" unit="N.m.s/rad" min="0.0" start="1.75e-7"/>
    <Float64 name="supply_voltage" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="Pump supply voltage at full throttle" unit="V" min="5e-324" start="18.0"/>
    <Float64 name="rho" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="Water density" unit="kg/m3" min="5e-324" start="1000.0"/>
    <Float64 name="g" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration" unit="m/s2" min="5e-324" start="9.81"/>
    <Float64 name="p_atm" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="Atmospheric pressure at the surface" unit="Pa" displayUnit="bar" min="5e-324" start="101325.0"/>
    <Float64 name="hull.length" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="Hull length l" unit="m" min="5e-324" start="0.68"/>
    <Float64 name="hull.width" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="Hull width d" unit="m" min="5e-324" start="0.1"/>
    <Float64 name="hull.centre_x" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="Hull centre from the aft end" unit="m" start="0.34"/>
    <Float64 name="hull.axial_drag_coefficient" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="Axial drag coefficient CA0" min="0.0" start="0.25"/>
    <Float64 name="hull.crossflow_drag_coefficient" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="Crossflow drag coefficient Cdn = CDq" min="0.0" start="1.2"/>
    <Float64 name="vehicle.tank_fore.mass" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): dry mass" unit="kg" min="0.0" start="0.065"/>
    <Float64 name="vehicle.tank_fore.buoyancy" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): buoyancy" unit="N" min="0.0" start="2.45"/>
    <Float64 name="vehicle.tank_fore.x" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): position forward from the aft end of the hull" unit="m" start="0.595"/>
    <Float64 name="vehicle.tank_fore.z" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): position down from the hull axis" unit="m" start="0.0"/>
    <Float64 name="vehicle.tank_aft.mass" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): dry mass" unit="kg" min="0.0" start="0.065"/>
    <Float64 name="vehicle.tank_aft.buoyancy" valueReference="60" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): buoyancy" unit="N" min="0.0" start="2.45"/>
    <Float64 name="vehicle.tank_aft.x" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): position forward from the aft end of the hull" unit="m" start="0.085"/>
    <Float64 name="vehicle.tank_aft.z" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): position down from the hull axis" unit="m" start="0.0"/>
    <Float64 name="vehicle.pump_fore.mass" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: dry mass" unit="kg" min="0.0" start="0.38"/>
    <Float64 name="vehicle.pump_fore.buoyancy" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: buoyancy" unit="N" min="0.0" start="1.02"/>
    <Float64 name="vehicle.pump_fore.x" valueReference="65" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: position forward from the aft end of the hull" unit="m" start="0.49"/>
    <Float64 name="vehicle.pump_fore.z" valueReference="66" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: position down from the hull axis" unit="m" start="0.015"/>
    <Float64 name="vehicle.pump_aft.mass" valueReference="67" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: dry mass" unit="kg" min="0.0" start="0.38"/>
    <Float64 name="vehicle.pump_aft.buoyancy" valueReference="68" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: buoyancy" unit="N" min="0.0" start="1.02"/>
    <Float64 name="vehicle.pump_aft.x" valueReference="69" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: position forward from the aft end of the hull" unit="m" start="0.19"/>
    <Float64 name="vehicle.pump_aft.z" valueReference="70" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: position down from the hull axis" unit="m" start="0.015"/>
    <Float64 name="vehicle.electronics.mass" valueReference="71" causality="parameter" variability="fixed" initial="exact" description="Component electronics: dry mass" unit="kg" min="0.0" start="0.65"/>
    <Float64 name="vehicle.electronics.buoyancy" valueReference="72" causality="parameter" variability="fixed" initial="exact" description="Component electronics: buoyancy" unit="N" min="0.0" start="10.3"/>
    <Float64 name="vehicle.electronics.x" valueReference="73" causality="parameter" variability="fixed" initial="exact" description="Component electronics: position forward from the aft end of the hull" unit="m" start="0.34"/>
    <Float64 name="vehicle.electronics.z" valueReference="74" causality="parameter" variability="fixed" initial="exact" description="Component electronics: position down from the hull axis" unit="m" start="-0.015"/>
    <Float64 name="vehicle.keel.mass" valueReference="75" causality="parameter" variability="fixed" initial="exact" description="Component keel: dry mass" unit="kg" min="0.0" start="0.01907"/>
    <Float64 name="vehicle.keel.buoyancy" valueReference="76" causality="parameter" variability="fixed" initial="exact" description="Component keel: buoyancy" unit="N" min="0.0" start="0.0165"/>
    <Float64 name="vehicle.keel.x" valueReference="77" causality="parameter" variability="fixed" initial="exact" description="Component keel: position forward from the aft end of the hull" unit="m" start="0.4549"/>
    <Float64 name="vehicle.keel.z" valueReference="78" causality="parameter" variability="fixed" initial="exact" description="Component keel: position down from the hull axis" unit="m" start="0.04"/>
    <Float64 name="time" valueReference="79" causality="independent" variability="continuous" description="Simulation time (the FMU&apos;s time: the end of the last step)" unit="s"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7"/>
    <Output valueReference="8"/>
    <Output valueReference="9"/>
    <Output valueReference="10"/>
    <Output valueReference="11"/>
    <Output valueReference="12"/>
    <Output valueReference="13"/>
    <Output valueReference="14"/>
    <Output valueReference="15"/>
    <Output valueReference="16"/>
    <Output valueReference="17"/>
    <Output valueReference="18"/>
    <Output valueReference="19"/>
    <Output valueReference="20"/>
    <Output valueReference="21"/>
    <Output valueReference="22"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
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
  </ModelStructure>
</fmiModelDescription>
