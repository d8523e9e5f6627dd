<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="VbsActuator" guid="{04458461-6cb2-9e7c-a4fa-a8d07869aa0b}" description="One VBS ballast tank: DC motor, pump, captive air and vent valve (MacLeod 2015; the VBS repository&apos;s docs/model.md, section 2). Input the tank&apos;s depth from a vehicle simulator; outputs include the water mass and the buoyancy change." generationTool="vbs-fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="VbsActuator" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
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
    <ScalarVariable name="voltage" valueReference="0" causality="input" variability="continuous" description="Motor voltage E (&gt;= 0; above supply_voltage the motor gets the supply&apos;s full voltage: taken as supply_voltage)">
      <Real unit="V" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vent_ratio" valueReference="1" causality="input" variability="continuous" description="Vent valve area ratio Av/At (0 closed; above vent_ratio_max the valve is fully open: taken as vent_ratio_max)">
      <Real min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="depth" valueReference="2" causality="input" variability="continuous" description="Depth of the tank below the surface (from the vehicle simulator; below 0 the tank is in the air, at atmospheric pressure)">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="water_volume" valueReference="3" causality="output" variability="continuous" description="Water volume in the tank Vw">
      <Real unit="m3" displayUnit="ml" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="fill_fraction" valueReference="4" causality="output" variability="continuous" description="Fill fraction Vw/Vt">
      <Real min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="flow_rate" valueReference="5" causality="output" variability="continuous" description="Net water flow into the tank dVw/dt">
      <Real unit="m3/s" displayUnit="ml/s"/>
    </ScalarVariable>
    <ScalarVariable name="tank_pressure" valueReference="6" causality="output" variability="continuous" description="Captive-air pressure Pg (absolute)">
      <Real unit="Pa" displayUnit="bar" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="current" valueReference="7" causality="output" variability="continuous" description="Motor current i">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="pump_speed" valueReference="8" causality="output" variability="continuous" description="Pump shaft speed omega (&gt;= 0)">
      <Real unit="rad/s" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="buoyancy_change" valueReference="9" causality="output" variability="continuous" description="Buoyancy change -rho g (Vw - Vw0), positive up">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="water_mass" valueReference="10" causality="output" variability="continuous" description="Water mass rho Vw">
      <Real unit="kg" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="power" valueReference="11" causality="output" variability="continuous" description="Electrical power E i">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="energy" valueReference="12" causality="output" variability="continuous" description="Electrical energy drawn, integral of E i">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="stalled" valueReference="13" causality="output" variability="discrete" description="The pump is stalled (held while powered, or below 1 % of its no-load speed after having run)">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="tank_volume" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="Tank volume Vt">
      <Real unit="m3" displayUnit="ml" min="5e-324" start="0.00025"/>
    </ScalarVariable>
    <ScalarVariable name="tank_area" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="Tank cross-section At (vent nozzle inlet)">
      <Real unit="m2" min="5e-324" start="0.00302"/>
    </ScalarVariable>
    <ScalarVariable name="precharge" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="Captive-air precharge Pg0 (absolute); wins over eq. 3">
      <Real unit="Pa" displayUnit="bar" min="5e-324" start="435187.5"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_limit" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="Tank pressure rating Pg,f (absolute)">
      <Real unit="Pa" displayUnit="bar" min="5e-324" start="2500000.0"/>
    </ScalarVariable>
    <ScalarVariable name="initial_fill" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="Initial fill fraction Vw/Vt">
      <Real min="0.0" max="0.9999999999999999" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="nominal_voltage" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="Nominal motor voltage (default of the analyses)">
      <Real unit="V" min="5e-324" start="18.0"/>
    </ScalarVariable>
    <ScalarVariable name="tubing_area" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="Tubing cross-section Ap (pump outlet)">
      <Real unit="m2" min="5e-324" start="5.7e-6"/>
    </ScalarVariable>
    <ScalarVariable name="nozzle_efficiency" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="Vent nozzle efficiency eta">
      <Real min="5e-324" max="1.0" start="0.9"/>
    </ScalarVariable>
    <ScalarVariable name="vent_ratio_max" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="Vent area ratio Av/At of the fully open valve">
      <Real min="0.0" max="0.9999999999999999" start="0.0003"/>
    </ScalarVariable>
    <ScalarVariable name="pump_displacement" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="Pump displacement delta per revolution">
      <Real unit="m3/rev" displayUnit="ml/rev" min="5e-324" start="7e-8"/>
    </ScalarVariable>
    <ScalarVariable name="volumetric_efficiency" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="Pump volumetric efficiency mu">
      <Real min="5e-324" max="1.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="motor_torque_constant" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="Motor torque constant Ke">
      <Real unit="N.m/A" min="5e-324" start="0.01772"/>
    </ScalarVariable>
    <ScalarVariable name="motor_speed_constant" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="Motor speed (back-EMF) constant Kb">
      <Real unit="V.s/rad" min="5e-324" start="0.01772"/>
    </ScalarVariable>
    <ScalarVariable name="motor_resistance" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="Motor resistance R">
      <Real unit="Ohm" min="5e-324" start="13.8"/>
    </ScalarVariable>
    <ScalarVariable name="motor_inductance" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="Motor inductance L">
      <Real unit="H" min="5e-324" start="0.00089"/>
    </ScalarVariable>
    <ScalarVariable name="inertia" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="Motor and pump inertia J">
      <Real unit="kg.m2" min="5e-324" start="8.4e-7"/>
    </ScalarVariable>
    <ScalarVariable name="viscous_damping" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="Motor viscous damping Bv">
      <Real unit="N.m.s/rad" min="0.0" start="1.75e-7"/>
    </ScalarVariable>
    <ScalarVariable name="rho" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="Water density">
      <Real unit="kg/m3" min="5e-324" start="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration">
      <Real unit="m/s2" min="5e-324" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="p_atm" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="Atmospheric pressure at the surface">
      <Real unit="Pa" displayUnit="bar" min="5e-324" start="101325.0"/>
    </ScalarVariable>
    <ScalarVariable name="supply_voltage" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="Pump supply voltage at full throttle">
      <Real unit="V" min="5e-324" start="18.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4"/>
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
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4"/>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
