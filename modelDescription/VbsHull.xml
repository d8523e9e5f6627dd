<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="VbsHull" guid="{7e369ffd-29a0-da79-5753-33fcb5726932}" description="The notional VBS vehicle&apos;s body alone: longitudinal 3-DOF dynamics (the VBS repository&apos;s docs/model.md, section 7) with the two tanks&apos; water masses as inputs and each tank&apos;s depth as outputs." generationTool="vbs-fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="VbsHull" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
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
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Model events: pump start and stop, stall, empty tank, warnings of the model&apos;s validity"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning"/>
    <Category name="logStatusError" description="Calls that return fmi2Error (always passed to the logger)"/>
    <Category name="logAll" description="Everything, including each call"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="60.0" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="fore.water_mass" valueReference="0" causality="input" variability="continuous" description="Water mass in the fore tank (from its actuator)">
      <Real unit="kg" min="0.0" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="aft.water_mass" valueReference="1" causality="input" variability="continuous" description="Water mass in the aft tank (from its actuator)">
      <Real unit="kg" min="0.0" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" variability="continuous" description="Horizontal position X (earth frame)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="depth" valueReference="3" causality="output" variability="continuous" description="Depth Z of the centre of buoyancy (earth frame, down)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pitch" valueReference="4" causality="output" variability="continuous" description="Pitch angle theta, nose up &gt; 0">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="5" causality="output" variability="continuous" description="Surge velocity (body frame)">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="w" valueReference="6" causality="output" variability="continuous" description="Heave velocity (body frame, down)">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="q" valueReference="7" causality="output" variability="continuous" description="Pitch rate">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="xg" valueReference="8" causality="output" variability="continuous" description="Centre of gravity forward of the centre of buoyancy">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="zg" valueReference="9" causality="output" variability="continuous" description="Centre of gravity below the centre of buoyancy">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="heave_velocity" valueReference="10" causality="output" variability="continuous" description="dZ/dt in the earth frame">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="fore.depth" valueReference="11" causality="output" variability="continuous" description="Depth of the fore tank (to its actuator)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="aft.depth" valueReference="12" causality="output" variability="continuous" description="Depth of the aft tank (to its actuator)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="initial_depth" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="Initial depth of the centre of buoyancy">
      <Real unit="m" start="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="initial_pitch" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="Initial pitch (ignored while trim_initial_pitch is true)">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="trim_initial_pitch" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="Start at the static pitch of the initial water (initial_pitch ignored)">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="initial_floating" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="Start at rest floating at the surface, at the stable floating equilibrium of the initial water (initial_depth, initial_pitch and trim_initial_pitch ignored)">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="initial_fore_water_mass" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="Water mass in the fore tank for the initial trim, and the input&apos;s value until set">
      <Real unit="kg" min="0.0" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="initial_aft_water_mass" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="Water mass in the aft tank for the initial trim, and the input&apos;s value until set">
      <Real unit="kg" min="0.0" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="rho" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="Water density">
      <Real unit="kg/m3" min="0.0" start="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration">
      <Real unit="m/s2" min="0.0" start="9.81"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3"/>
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
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
