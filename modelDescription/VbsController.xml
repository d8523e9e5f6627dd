<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="VbsController" guid="{406b6f86-866a-71ea-5ef1-e55ea54a8d27}" description="Depth and pitch hold with the VBS alone (the VBS repository&apos;s docs/model.md, section 13): measured depth, pitch, pitch rate and pump current and the setpoints in; the pump voltages, vent ratios and selector out, each named as the VbsVehicle input it drives. Sampled every period; designed from its parameters." generationTool="vbs-fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="VbsController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <ScalarVariable name="depth" valueReference="0" causality="input" variability="continuous" description="Measured depth of the centre of buoyancy (VbsVehicle&apos;s depth; read as the pressure sensor reads it: 0 above the surface)">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pitch" valueReference="1" causality="input" variability="continuous" description="Measured pitch, nose up &gt; 0 (VbsVehicle&apos;s pitch)">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q" valueReference="2" causality="input" variability="continuous" description="Measured pitch rate (VbsVehicle&apos;s q)">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="fore.current" valueReference="3" causality="input" variability="continuous" description="Measured current of the fore pump (VbsVehicle&apos;s fore.current; with a shared pump the current is attributed to the tank it feeds: the two are summed)">
      <Real unit="A" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.current" valueReference="4" causality="input" variability="continuous" description="Measured current of the aft pump (VbsVehicle&apos;s aft.current)">
      <Real unit="A" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="depth_setpoint" valueReference="5" causality="input" variability="continuous" description="The depth to hold (of the centre of buoyancy)">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pitch_setpoint" valueReference="6" causality="input" variability="continuous" description="The pitch to hold">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="fore.voltage" valueReference="7" causality="output" variability="continuous" description="Command: the fore pump&apos;s voltage (with a shared pump: the pump&apos;s, on the tank it feeds, 0 on the other); to VbsVehicle&apos;s fore.voltage">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="fore.vent_ratio" valueReference="8" causality="output" variability="continuous" description="Command: the fore vent&apos;s area ratio (0 closed … vent_ratio_max); to VbsVehicle&apos;s fore.vent_ratio">
      <Real min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.voltage" valueReference="9" causality="output" variability="continuous" description="Command: the aft pump&apos;s voltage (with a shared pump: the pump&apos;s, on the tank it feeds, 0 on the other); to VbsVehicle&apos;s aft.voltage">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="aft.vent_ratio" valueReference="10" causality="output" variability="continuous" description="Command: the aft vent&apos;s area ratio (0 closed … vent_ratio_max); to VbsVehicle&apos;s aft.vent_ratio">
      <Real min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="selector" valueReference="11" causality="output" variability="discrete" description="Command: the tank the shared pump feeds, 1 fore, 0 aft (it moves only while the pump is off); to VbsVehicle&apos;s selector">
      <Integer min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="estimated_depth" valueReference="12" causality="output" variability="continuous" description="The observer&apos;s depth">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="estimated_descent_rate" valueReference="13" causality="output" variability="continuous" description="The observer&apos;s descent rate (down &gt; 0)">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="estimated_buoyancy" valueReference="14" causality="output" variability="continuous" description="The observer&apos;s unmodelled net buoyancy beta (up &gt; 0)">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="estimated_pitch" valueReference="15" causality="output" variability="continuous" description="The observer&apos;s pitch">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="estimated_moment" valueReference="16" causality="output" variability="continuous" description="The observer&apos;s unmodelled pitch moment mu">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="fore.estimated_water" valueReference="17" causality="output" variability="continuous" description="The observer&apos;s water in the fore tank">
      <Real unit="m3" displayUnit="ml"/>
    </ScalarVariable>
    <ScalarVariable name="aft.estimated_water" valueReference="18" causality="output" variability="continuous" description="The observer&apos;s water in the aft tank">
      <Real unit="m3" displayUnit="ml"/>
    </ScalarVariable>
    <ScalarVariable name="fore.water_target" valueReference="19" causality="output" variability="continuous" description="The law&apos;s water target for the fore tank">
      <Real unit="m3" displayUnit="ml"/>
    </ScalarVariable>
    <ScalarVariable name="aft.water_target" valueReference="20" causality="output" variability="continuous" description="The law&apos;s water target for the aft tank">
      <Real unit="m3" displayUnit="ml"/>
    </ScalarVariable>
    <ScalarVariable name="depth_reference" valueReference="21" causality="output" variability="continuous" description="The law&apos;s depth reference (law vbs)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pitch_reference" valueReference="22" causality="output" variability="continuous" description="The law&apos;s pitch reference (law vbs)">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="period" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="The control period: the controller steps at k x period from the start (vbs simulate&apos;s: 0.05 s, 20 Hz)">
      <Real unit="s" min="0.001" max="1.0" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="depth_sample_period" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="How often the depth is measured, rounded to whole periods (the pool vehicle&apos;s telemetry: 10 Hz)">
      <Real unit="s" min="5e-324" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="attitude_sample_period" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="How often pitch and pitch rate are measured, rounded to whole periods (20 Hz)">
      <Real unit="s" min="5e-324" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="law" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="The law: 0 the project&apos;s (the model-based cascade with its observer and energy-aware servo), 1 the plain PID baseline (docs/model.md section 13)">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="shared_pump" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="One pump for both tanks behind a selector valve (as VbsVehicle&apos;s shared_pump); false: a pump per tank">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="fore.initial_fill" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="The fore tank&apos;s fill at the start, as the controller assumes it (VbsVehicle&apos;s fore.initial_fill)">
      <Real min="0.0" max="0.9999999999999999" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="aft.initial_fill" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="The aft tank&apos;s fill at the start, as the controller assumes it (VbsVehicle&apos;s aft.initial_fill)">
      <Real min="0.0" max="0.9999999999999999" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="tank_volume" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="Tank volume Vt">
      <Real unit="m3" displayUnit="ml" min="5e-324" start="0.00025"/>
    </ScalarVariable>
    <ScalarVariable name="tank_area" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="Tank cross-section At (vent nozzle inlet)">
      <Real unit="m2" min="5e-324" start="0.00302"/>
    </ScalarVariable>
    <ScalarVariable name="precharge" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="Captive-air precharge Pg0 (absolute); wins over eq. 3">
      <Real unit="Pa" displayUnit="bar" min="5e-324" start="435187.5"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_limit" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="Tank pressure rating Pg,f (absolute)">
      <Real unit="Pa" displayUnit="bar" min="5e-324" start="2500000.0"/>
    </ScalarVariable>
    <ScalarVariable name="nominal_voltage" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="Nominal motor voltage (default of the analyses)">
      <Real unit="V" min="5e-324" start="18.0"/>
    </ScalarVariable>
    <ScalarVariable name="tubing_area" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="Tubing cross-section Ap (pump outlet)">
      <Real unit="m2" min="5e-324" start="5.7e-6"/>
    </ScalarVariable>
    <ScalarVariable name="nozzle_efficiency" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="Vent nozzle efficiency eta">
      <Real min="5e-324" max="1.0" start="0.9"/>
    </ScalarVariable>
    <ScalarVariable name="vent_ratio_max" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="Vent area ratio Av/At of the fully open valve">
      <Real min="0.0" max="0.9999999999999999" start="0.0003"/>
    </ScalarVariable>
    <ScalarVariable name="pump_displacement" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="Pump displacement delta per revolution">
      <Real unit="m3/rev" displayUnit="ml/rev" min="5e-324" start="7e-8"/>
    </ScalarVariable>
    <ScalarVariable name="volumetric_efficiency" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="Pump volumetric efficiency mu">
      <Real min="5e-324" max="1.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="motor_torque_constant" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="Motor torque constant Ke">
      <Real unit="N.m/A" min="5e-324" start="0.01772"/>
    </ScalarVariable>
    <ScalarVariable name="motor_speed_constant" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="Motor speed (back-EMF) constant Kb">
      <Real unit="V.s/rad" min="5e-324" start="0.01772"/>
    </ScalarVariable>
    <ScalarVariable name="motor_resistance" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="Motor resistance R">
      <Real unit="Ohm" min="5e-324" start="13.8"/>
    </ScalarVariable>
    <ScalarVariable name="motor_inductance" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="Motor inductance L">
      <Real unit="H" min="5e-324" start="0.00089"/>
    </ScalarVariable>
    <ScalarVariable name="inertia" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="Motor and pump inertia J">
      <Real unit="kg.m2" min="5e-324" start="8.4e-7"/>
    </ScalarVariable>
    <ScalarVariable name="viscous_damping" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="Motor viscous damping Bv">
      <Real unit="N.m.s/rad" min="0.0" start="1.75e-7"/>
    </ScalarVariable>
    <ScalarVariable name="supply_voltage" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="Pump supply voltage at full throttle">
      <Real unit="V" min="5e-324" start="18.0"/>
    </ScalarVariable>
    <ScalarVariable name="rho" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="Water density">
      <Real unit="kg/m3" min="5e-324" start="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration">
      <Real unit="m/s2" min="5e-324" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="p_atm" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="Atmospheric pressure at the surface">
      <Real unit="Pa" displayUnit="bar" min="5e-324" start="101325.0"/>
    </ScalarVariable>
    <ScalarVariable name="hull.length" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="Hull length l">
      <Real unit="m" min="5e-324" start="0.68"/>
    </ScalarVariable>
    <ScalarVariable name="hull.width" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="Hull width d">
      <Real unit="m" min="5e-324" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="hull.centre_x" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="Hull centre from the aft end">
      <Real unit="m" start="0.34"/>
    </ScalarVariable>
    <ScalarVariable name="hull.axial_drag_coefficient" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="Axial drag coefficient CA0">
      <Real min="0.0" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="hull.crossflow_drag_coefficient" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="Crossflow drag coefficient Cdn = CDq">
      <Real min="0.0" start="1.2"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_fore.mass" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): dry mass">
      <Real unit="kg" min="0.0" start="0.065"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_fore.buoyancy" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): buoyancy">
      <Real unit="N" min="0.0" start="2.45"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_fore.x" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): position forward from the aft end of the hull">
      <Real unit="m" start="0.595"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_fore.z" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): position down from the hull axis">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_aft.mass" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): dry mass">
      <Real unit="kg" min="0.0" start="0.065"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_aft.buoyancy" valueReference="60" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): buoyancy">
      <Real unit="N" min="0.0" start="2.45"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_aft.x" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): position forward from the aft end of the hull">
      <Real unit="m" start="0.085"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_aft.z" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): position down from the hull axis">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_fore.mass" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: dry mass">
      <Real unit="kg" min="0.0" start="0.38"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_fore.buoyancy" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: buoyancy">
      <Real unit="N" min="0.0" start="1.02"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_fore.x" valueReference="65" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: position forward from the aft end of the hull">
      <Real unit="m" start="0.49"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_fore.z" valueReference="66" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: position down from the hull axis">
      <Real unit="m" start="0.015"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_aft.mass" valueReference="67" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: dry mass">
      <Real unit="kg" min="0.0" start="0.38"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_aft.buoyancy" valueReference="68" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: buoyancy">
      <Real unit="N" min="0.0" start="1.02"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_aft.x" valueReference="69" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: position forward from the aft end of the hull">
      <Real unit="m" start="0.19"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_aft.z" valueReference="70" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: position down from the hull axis">
      <Real unit="m" start="0.015"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.electronics.mass" valueReference="71" causality="parameter" variability="fixed" initial="exact" description="Component electronics: dry mass">
      <Real unit="kg" min="0.0" start="0.65"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.electronics.buoyancy" valueReference="72" causality="parameter" variability="fixed" initial="exact" description="Component electronics: buoyancy">
      <Real unit="N" min="0.0" start="10.3"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.electronics.x" valueReference="73" causality="parameter" variability="fixed" initial="exact" description="Component electronics: position forward from the aft end of the hull">
      <Real unit="m" start="0.34"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.electronics.z" valueReference="74" causality="parameter" variability="fixed" initial="exact" description="Component electronics: position down from the hull axis">
      <Real unit="m" start="-0.015"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.keel.mass" valueReference="75" causality="parameter" variability="fixed" initial="exact" description="Component keel: dry mass">
      <Real unit="kg" min="0.0" start="0.01907"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.keel.buoyancy" valueReference="76" causality="parameter" variability="fixed" initial="exact" description="Component keel: buoyancy">
      <Real unit="N" min="0.0" start="0.0165"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.keel.x" valueReference="77" causality="parameter" variability="fixed" initial="exact" description="Component keel: position forward from the aft end of the hull">
      <Real unit="m" start="0.4549"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.keel.z" valueReference="78" causality="parameter" variability="fixed" initial="exact" description="Component keel: position down from the hull axis">
      <Real unit="m" start="0.04"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
