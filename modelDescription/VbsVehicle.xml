<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="VbsVehicle" guid="{7aab2548-74e3-f861-1086-6daba564acec}" description="The notional VBS vehicle: fore and aft actuators and the 3-DOF longitudinal dynamics, integrated monolithically (the VBS repository&apos;s docs/model.md, sections 2 and 7)." generationTool="vbs-fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="VbsVehicle" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Unit name="m3/s">
      <BaseUnit m="3" s="-1"/>
      <DisplayUnit name="ml/s" factor="1000000.0"/>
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
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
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
  <DefaultExperiment startTime="0.0" stopTime="60.0" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="fore.voltage" valueReference="0" causality="input" variability="continuous" description="Motor voltage of the fore pump (&gt;= 0; above fore.supply_voltage the motor gets the supply&apos;s full voltage: taken as fore.supply_voltage)">
      <Real unit="V" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="fore.vent_ratio" valueReference="1" causality="input" variability="continuous" description="Vent area ratio of the fore tank (0 closed; above fore.vent_ratio_max the valve is fully open: taken as fore.vent_ratio_max)">
      <Real min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.voltage" valueReference="2" causality="input" variability="continuous" description="Motor voltage of the aft pump (&gt;= 0; above aft.supply_voltage the motor gets the supply&apos;s full voltage: taken as aft.supply_voltage)">
      <Real unit="V" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.vent_ratio" valueReference="3" causality="input" variability="continuous" description="Vent area ratio of the aft tank (0 closed; above aft.vent_ratio_max the valve is fully open: taken as aft.vent_ratio_max)">
      <Real min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="4" causality="output" variability="continuous" description="Horizontal position X (earth frame)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="depth" valueReference="5" causality="output" variability="continuous" description="Depth Z of the centre of buoyancy (earth frame, down)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pitch" valueReference="6" causality="output" variability="continuous" description="Pitch angle theta, nose up &gt; 0">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="7" causality="output" variability="continuous" description="Surge velocity (body frame)">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="w" valueReference="8" causality="output" variability="continuous" description="Heave velocity (body frame, down)">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="q" valueReference="9" causality="output" variability="continuous" description="Pitch rate">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="xg" valueReference="10" causality="output" variability="continuous" description="Centre of gravity forward of the centre of buoyancy">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="zg" valueReference="11" causality="output" variability="continuous" description="Centre of gravity below the centre of buoyancy">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="heave_velocity" valueReference="12" causality="output" variability="continuous" description="dZ/dt in the earth frame">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="fore.water_volume" valueReference="13" causality="output" variability="continuous" description="Water volume in the tank Vw">
      <Real unit="m3" displayUnit="ml" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="fore.fill_fraction" valueReference="14" causality="output" variability="continuous" description="Fill fraction Vw/Vt">
      <Real min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="fore.flow_rate" valueReference="15" causality="output" variability="continuous" description="Net water flow into the tank dVw/dt">
      <Real unit="m3/s" displayUnit="ml/s"/>
    </ScalarVariable>
    <ScalarVariable name="fore.tank_pressure" valueReference="16" causality="output" variability="continuous" description="Captive-air pressure Pg (absolute)">
      <Real unit="Pa" displayUnit="bar" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="fore.current" valueReference="17" causality="output" variability="continuous" description="Motor current i">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="fore.pump_speed" valueReference="18" causality="output" variability="continuous" description="Pump shaft speed omega (&gt;= 0)">
      <Real unit="rad/s" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="fore.buoyancy_change" valueReference="19" causality="output" variability="continuous" description="Buoyancy change -rho g (Vw - Vw0), positive up">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="fore.water_mass" valueReference="20" causality="output" variability="continuous" description="Water mass rho Vw">
      <Real unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="fore.power" valueReference="21" causality="output" variability="continuous" description="Electrical power E i">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="fore.energy" valueReference="22" causality="output" variability="continuous" description="Electrical energy drawn, integral of E i">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="fore.stalled" valueReference="23" causality="output" variability="discrete" description="The pump is stalled (held while powered, or below 1 % of its no-load speed after having run)">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="fore.depth" valueReference="24" causality="output" variability="continuous" description="Depth of the fore tank">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="aft.water_volume" valueReference="25" causality="output" variability="continuous" description="Water volume in the tank Vw">
      <Real unit="m3" displayUnit="ml" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.fill_fraction" valueReference="26" causality="output" variability="continuous" description="Fill fraction Vw/Vt">
      <Real min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.flow_rate" valueReference="27" causality="output" variability="continuous" description="Net water flow into the tank dVw/dt">
      <Real unit="m3/s" displayUnit="ml/s"/>
    </ScalarVariable>
    <ScalarVariable name="aft.tank_pressure" valueReference="28" causality="output" variability="continuous" description="Captive-air pressure Pg (absolute)">
      <Real unit="Pa" displayUnit="bar" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.current" valueReference="29" causality="output" variability="continuous" description="Motor current i">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="aft.pump_speed" valueReference="30" causality="output" variability="continuous" description="Pump shaft speed omega (&gt;= 0)">
      <Real unit="rad/s" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.buoyancy_change" valueReference="31" causality="output" variability="continuous" description="Buoyancy change -rho g (Vw - Vw0), positive up">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="aft.water_mass" valueReference="32" causality="output" variability="continuous" description="Water mass rho Vw">
      <Real unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.power" valueReference="33" causality="output" variability="continuous" description="Electrical power E i">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="aft.energy" valueReference="34" causality="output" variability="continuous" description="Electrical energy drawn, integral of E i">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="aft.stalled" valueReference="35" causality="output" variability="discrete" description="The pump is stalled (held while powered, or below 1 % of its no-load speed after having run)">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="aft.depth" valueReference="36" causality="output" variability="continuous" description="Depth of the aft tank">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="initial_depth" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="Initial depth of the centre of buoyancy">
      <Real unit="m" start="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="initial_pitch" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="Initial pitch (ignored while trim_initial_pitch is true)">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="trim_initial_pitch" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="Start at the static pitch of the initial water (initial_pitch ignored)">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="initial_floating" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="Start at rest floating at the surface, at the stable floating equilibrium of the initial water (initial_depth, initial_pitch and trim_initial_pitch ignored)">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="fore.tank_volume" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="Tank volume Vt">
      <Real unit="m3" displayUnit="ml" min="5e-324" start="0.00025"/>
    </ScalarVariable>
    <ScalarVariable name="fore.tank_area" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="Tank cross-section At (vent nozzle inlet)">
      <Real unit="m2" min="5e-324" start="0.00302"/>
    </ScalarVariable>
    <ScalarVariable name="fore.precharge" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="Captive-air precharge Pg0 (absolute); wins over eq. 3">
      <Real unit="Pa" displayUnit="bar" min="5e-324" start="435187.5"/>
    </ScalarVariable>
    <ScalarVariable name="fore.pressure_limit" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="Tank pressure rating Pg,f (absolute)">
      <Real unit="Pa" displayUnit="bar" min="5e-324" start="2500000.0"/>
    </ScalarVariable>
    <ScalarVariable name="fore.initial_fill" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="Initial fill fraction Vw/Vt">
      <Real min="0.0" max="0.9999999999999999" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="fore.nominal_voltage" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="Nominal motor voltage (default of the analyses)">
      <Real unit="V" min="5e-324" start="18.0"/>
    </ScalarVariable>
    <ScalarVariable name="fore.tubing_area" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="Tubing cross-section Ap (pump outlet)">
      <Real unit="m2" min="5e-324" start="5.7e-6"/>
    </ScalarVariable>
    <ScalarVariable name="fore.nozzle_efficiency" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="Vent nozzle efficiency eta">
      <Real min="5e-324" max="1.0" start="0.9"/>
    </ScalarVariable>
    <ScalarVariable name="fore.vent_ratio_max" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="Vent area ratio Av/At of the fully open valve">
      <Real min="0.0" max="0.9999999999999999" start="0.0003"/>
    </ScalarVariable>
    <ScalarVariable name="fore.pump_displacement" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="Pump displacement delta per revolution">
      <Real unit="m3/rev" displayUnit="ml/rev" min="5e-324" start="7e-8"/>
    </ScalarVariable>
    <ScalarVariable name="fore.volumetric_efficiency" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="Pump volumetric efficiency mu">
      <Real min="5e-324" max="1.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="fore.motor_torque_constant" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="Motor torque constant Ke">
      <Real unit="N.m/A" min="5e-324" start="0.01772"/>
    </ScalarVariable>
    <ScalarVariable name="fore.motor_speed_constant" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="Motor speed (back-EMF) constant Kb">
      <Real unit="V.s/rad" min="5e-324" start="0.01772"/>
    </ScalarVariable>
    <ScalarVariable name="fore.motor_resistance" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="Motor resistance R">
      <Real unit="Ohm" min="5e-324" start="13.8"/>
    </ScalarVariable>
    <ScalarVariable name="fore.motor_inductance" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="Motor inductance L">
      <Real unit="H" min="5e-324" start="0.00089"/>
    </ScalarVariable>
    <ScalarVariable name="fore.inertia" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="Motor and pump inertia J">
      <Real unit="kg.m2" min="5e-324" start="8.4e-7"/>
    </ScalarVariable>
    <ScalarVariable name="fore.viscous_damping" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="Motor viscous damping Bv">
      <Real unit="N.m.s/rad" min="0.0" start="1.75e-7"/>
    </ScalarVariable>
    <ScalarVariable name="aft.tank_volume" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="Tank volume Vt">
      <Real unit="m3" displayUnit="ml" min="5e-324" start="0.00025"/>
    </ScalarVariable>
    <ScalarVariable name="aft.tank_area" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="Tank cross-section At (vent nozzle inlet)">
      <Real unit="m2" min="5e-324" start="0.00302"/>
    </ScalarVariable>
    <ScalarVariable name="aft.precharge" valueReference="60" causality="parameter" variability="fixed" initial="exact" description="Captive-air precharge Pg0 (absolute); wins over eq. 3">
      <Real unit="Pa" displayUnit="bar" min="5e-324" start="435187.5"/>
    </ScalarVariable>
    <ScalarVariable name="aft.pressure_limit" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="Tank pressure rating Pg,f (absolute)">
      <Real unit="Pa" displayUnit="bar" min="5e-324" start="2500000.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.initial_fill" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="Initial fill fraction Vw/Vt">
      <Real min="0.0" max="0.9999999999999999" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="aft.nominal_voltage" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="Nominal motor voltage (default of the analyses)">
      <Real unit="V" min="5e-324" start="18.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.tubing_area" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="Tubing cross-section Ap (pump outlet)">
      <Real unit="m2" min="5e-324" start="5.7e-6"/>
    </ScalarVariable>
    <ScalarVariable name="aft.nozzle_efficiency" valueReference="65" causality="parameter" variability="fixed" initial="exact" description="Vent nozzle efficiency eta">
      <Real min="5e-324" max="1.0" start="0.9"/>
    </ScalarVariable>
    <ScalarVariable name="aft.vent_ratio_max" valueReference="66" causality="parameter" variability="fixed" initial="exact" description="Vent area ratio Av/At of the fully open valve">
      <Real min="0.0" max="0.9999999999999999" start="0.0003"/>
    </ScalarVariable>
    <ScalarVariable name="aft.pump_displacement" valueReference="67" causality="parameter" variability="fixed" initial="exact" description="Pump displacement delta per revolution">
      <Real unit="m3/rev" displayUnit="ml/rev" min="5e-324" start="7e-8"/>
    </ScalarVariable>
    <ScalarVariable name="aft.volumetric_efficiency" valueReference="68" causality="parameter" variability="fixed" initial="exact" description="Pump volumetric efficiency mu">
      <Real min="5e-324" max="1.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.motor_torque_constant" valueReference="69" causality="parameter" variability="fixed" initial="exact" description="Motor torque constant Ke">
      <Real unit="N.m/A" min="5e-324" start="0.01772"/>
    </ScalarVariable>
    <ScalarVariable name="aft.motor_speed_constant" valueReference="70" causality="parameter" variability="fixed" initial="exact" description="Motor speed (back-EMF) constant Kb">
      <Real unit="V.s/rad" min="5e-324" start="0.01772"/>
    </ScalarVariable>
    <ScalarVariable name="aft.motor_resistance" valueReference="71" causality="parameter" variability="fixed" initial="exact" description="Motor resistance R">
      <Real unit="Ohm" min="5e-324" start="13.8"/>
    </ScalarVariable>
    <ScalarVariable name="aft.motor_inductance" valueReference="72" causality="parameter" variability="fixed" initial="exact" description="Motor inductance L">
      <Real unit="H" min="5e-324" start="0.00089"/>
    </ScalarVariable>
    <ScalarVariable name="aft.inertia" valueReference="73" causality="parameter" variability="fixed" initial="exact" description="Motor and pump inertia J">
      <Real unit="kg.m2" min="5e-324" start="8.4e-7"/>
    </ScalarVariable>
    <ScalarVariable name="aft.viscous_damping" valueReference="74" causality="parameter" variability="fixed" initial="exact" description="Motor viscous damping Bv">
      <Real unit="N.m.s/rad" min="0.0" start="1.75e-7"/>
    </ScalarVariable>
    <ScalarVariable name="rho" valueReference="75" causality="parameter" variability="fixed" initial="exact" description="Water density">
      <Real unit="kg/m3" min="5e-324" start="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="76" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration">
      <Real unit="m/s2" min="5e-324" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="p_atm" valueReference="77" causality="parameter" variability="fixed" initial="exact" description="Atmospheric pressure at the surface">
      <Real unit="Pa" displayUnit="bar" min="5e-324" start="101325.0"/>
    </ScalarVariable>
    <ScalarVariable name="fore.supply_voltage" valueReference="78" causality="parameter" variability="fixed" initial="exact" description="Pump supply voltage at full throttle">
      <Real unit="V" min="5e-324" start="18.0"/>
    </ScalarVariable>
    <ScalarVariable name="aft.supply_voltage" valueReference="79" causality="parameter" variability="fixed" initial="exact" description="Pump supply voltage at full throttle">
      <Real unit="V" min="5e-324" start="18.0"/>
    </ScalarVariable>
    <ScalarVariable name="hull.length" valueReference="80" causality="parameter" variability="fixed" initial="exact" description="Hull length l">
      <Real unit="m" min="5e-324" start="0.68"/>
    </ScalarVariable>
    <ScalarVariable name="hull.width" valueReference="81" causality="parameter" variability="fixed" initial="exact" description="Hull width d">
      <Real unit="m" min="5e-324" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="hull.centre_x" valueReference="82" causality="parameter" variability="fixed" initial="exact" description="Hull centre from the aft end">
      <Real unit="m" start="0.34"/>
    </ScalarVariable>
    <ScalarVariable name="hull.axial_drag_coefficient" valueReference="83" causality="parameter" variability="fixed" initial="exact" description="Axial drag coefficient CA0">
      <Real min="0.0" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="hull.crossflow_drag_coefficient" valueReference="84" causality="parameter" variability="fixed" initial="exact" description="Crossflow drag coefficient Cdn = CDq">
      <Real min="0.0" start="1.2"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_fore.mass" valueReference="85" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): dry mass">
      <Real unit="kg" min="0.0" start="0.065"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_fore.buoyancy" valueReference="86" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): buoyancy">
      <Real unit="N" min="0.0" start="2.45"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_fore.x" valueReference="87" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): position forward from the aft end of the hull">
      <Real unit="m" start="0.595"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_fore.z" valueReference="88" causality="parameter" variability="fixed" initial="exact" description="Component tank_fore (the fore tank, without its water): position down from the hull axis">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_aft.mass" valueReference="89" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): dry mass">
      <Real unit="kg" min="0.0" start="0.065"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_aft.buoyancy" valueReference="90" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): buoyancy">
      <Real unit="N" min="0.0" start="2.45"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_aft.x" valueReference="91" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): position forward from the aft end of the hull">
      <Real unit="m" start="0.085"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.tank_aft.z" valueReference="92" causality="parameter" variability="fixed" initial="exact" description="Component tank_aft (the aft tank, without its water): position down from the hull axis">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_fore.mass" valueReference="93" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: dry mass">
      <Real unit="kg" min="0.0" start="0.38"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_fore.buoyancy" valueReference="94" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: buoyancy">
      <Real unit="N" min="0.0" start="1.02"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_fore.x" valueReference="95" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: position forward from the aft end of the hull">
      <Real unit="m" start="0.49"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_fore.z" valueReference="96" causality="parameter" variability="fixed" initial="exact" description="Component pump_fore: position down from the hull axis">
      <Real unit="m" start="0.015"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_aft.mass" valueReference="97" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: dry mass">
      <Real unit="kg" min="0.0" start="0.38"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_aft.buoyancy" valueReference="98" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: buoyancy">
      <Real unit="N" min="0.0" start="1.02"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_aft.x" valueReference="99" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: position forward from the aft end of the hull">
      <Real unit="m" start="0.19"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.pump_aft.z" valueReference="100" causality="parameter" variability="fixed" initial="exact" description="Component pump_aft: position down from the hull axis">
      <Real unit="m" start="0.015"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.electronics.mass" valueReference="101" causality="parameter" variability="fixed" initial="exact" description="Component electronics: dry mass">
      <Real unit="kg" min="0.0" start="0.65"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.electronics.buoyancy" valueReference="102" causality="parameter" variability="fixed" initial="exact" description="Component electronics: buoyancy">
      <Real unit="N" min="0.0" start="10.3"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.electronics.x" valueReference="103" causality="parameter" variability="fixed" initial="exact" description="Component electronics: position forward from the aft end of the hull">
      <Real unit="m" start="0.34"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.electronics.z" valueReference="104" causality="parameter" variability="fixed" initial="exact" description="Component electronics: position down from the hull axis">
      <Real unit="m" start="-0.015"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.keel.mass" valueReference="105" causality="parameter" variability="fixed" initial="exact" description="Component keel: dry mass">
      <Real unit="kg" min="0.0" start="0.01907"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.keel.buoyancy" valueReference="106" causality="parameter" variability="fixed" initial="exact" description="Component keel: buoyancy">
      <Real unit="N" min="0.0" start="0.0165"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.keel.x" valueReference="107" causality="parameter" variability="fixed" initial="exact" description="Component keel: position forward from the aft end of the hull">
      <Real unit="m" start="0.4549"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.keel.z" valueReference="108" causality="parameter" variability="fixed" initial="exact" description="Component keel: position down from the hull axis">
      <Real unit="m" start="0.04"/>
    </ScalarVariable>
    <ScalarVariable name="shared_pump" valueReference="109" causality="parameter" variability="fixed" initial="exact" description="One pump for both tanks, its flow directed by the selector valve (the pool prototype&apos;s topology); false: a pump per tank (the notional vehicle&apos;s). With a shared pump it is the fore side&apos;s motor and pump parameters (fore.*) that describe it">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="selector" valueReference="110" causality="input" variability="discrete" description="The tank the shared pump feeds: 1 fore, 0 aft (at boot: aft), as the selector column of vbs simulate&apos;s CSV and the selector servo. The pump runs at the larger of fore.voltage and aft.voltage (a controller puts it on the side it feeds and 0 on the other); ignored with a pump per tank">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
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
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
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
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
