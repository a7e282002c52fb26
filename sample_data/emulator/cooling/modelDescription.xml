<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="ThreeZoneCoolingEmulator"
  guid="{7c1f3a52-5d1e-4c56-9a1e-3b0c2f1d7e02}"
  description="MPC Studio sample emulator: three-zone office building like LBNL71T with a cooling heat pump per zone (see EMULATOR.md)"
  generationTool="MPC Studio sample_data/emulator/generate.py"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="ThreeZoneCoolingEmulator" canNotUseMemoryManagementFunctions="true">
    <SourceFiles>
      <File name="emulator.c"/>
    </SourceFiles>
  </ModelExchange>
  <CoSimulation modelIdentifier="ThreeZoneCoolingEmulator" canHandleVariableCommunicationStepSize="true"
    canNotUseMemoryManagementFunctions="true">
    <SourceFiles>
      <File name="emulator.c"/>
    </SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="K"><BaseUnit K='1'/></Unit>
    <Unit name="W"><BaseUnit kg='1' m='2' s='-3'/></Unit>
    <Unit name="W/m2"><BaseUnit kg='1' s='-3'/></Unit>
    <Unit name="m/s"><BaseUnit m='1' s='-1'/></Unit>
    <Unit name="1"/>
    <Unit name="deg"><BaseUnit rad='1' factor='0.017453292519943295'/></Unit>
    <Unit name="s"><BaseUnit s='1'/></Unit>
    <Unit name="m"><BaseUnit m='1'/></Unit>
    <Unit name="m2"><BaseUnit m='2'/></Unit>
    <Unit name="m3/s"><BaseUnit m='3' s='-1'/></Unit>
    <Unit name="W/(m.K)"><BaseUnit kg='1' m='1' s='-3' K='-1'/></Unit>
    <Unit name="W/(m2.K)"><BaseUnit kg='1' s='-3' K='-1'/></Unit>
    <Unit name="J/(m2.K)"><BaseUnit kg='1' s='-2' K='-1'/></Unit>
    <Unit name="1/h"><BaseUnit s='-1' factor='0.0002777777777777778'/></Unit>
    <Unit name="s/(m.h)"><BaseUnit m='-1' factor='0.0002777777777777778'/></Unit>
    <Unit name="K/s"><BaseUnit K='1' s='-1'/></Unit>
    <Unit name="1/s"><BaseUnit s='-1'/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="604800.0" stepSize="600.0"/>
  <ModelVariables>
    <ScalarVariable name="weaTDryBul" valueReference="0" causality="input" variability="continuous" description="Outdoor dry-bulb temperature">
      <Real unit="K" start="273.15"/>
    </ScalarVariable>
    <ScalarVariable name="weaTBlaSky" valueReference="1" causality="input" variability="continuous" description="Black-body sky temperature (used when weaHHorIR &lt;= 0)">
      <Real unit="K" start="263.15"/>
    </ScalarVariable>
    <ScalarVariable name="weaHGloHor" valueReference="2" causality="input" variability="continuous" description="Global horizontal irradiance">
      <Real unit="W/m2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="weaHDirNor" valueReference="3" causality="input" variability="continuous" description="Direct normal irradiance">
      <Real unit="W/m2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="weaHDifHor" valueReference="4" causality="input" variability="continuous" description="Diffuse horizontal irradiance">
      <Real unit="W/m2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="weaHHorIR" valueReference="5" causality="input" variability="continuous" description="Horizontal infrared irradiance from the sky (&lt;= 0: use weaTBlaSky)">
      <Real unit="W/m2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="weaWinSpe" valueReference="6" causality="input" variability="continuous" description="Wind speed">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="weaRelHum" valueReference="7" causality="input" variability="continuous" description="Outdoor relative humidity">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="intConGai_wes" valueReference="8" causality="input" variability="continuous" description="Convective internal gain, west office">
      <Real unit="W" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="intConGai_hal" valueReference="9" causality="input" variability="continuous" description="Convective internal gain, core hall">
      <Real unit="W" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="intConGai_eas" valueReference="10" causality="input" variability="continuous" description="Convective internal gain, east office">
      <Real unit="W" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="intRadGai_wes" valueReference="11" causality="input" variability="continuous" description="Radiative internal gain, west office">
      <Real unit="W" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="intRadGai_hal" valueReference="12" causality="input" variability="continuous" description="Radiative internal gain, core hall">
      <Real unit="W" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="intRadGai_eas" valueReference="13" causality="input" variability="continuous" description="Radiative internal gain, east office">
      <Real unit="W" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="intLatGai_wes" valueReference="14" causality="input" variability="continuous" description="Latent internal gain, west office">
      <Real unit="W" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="intLatGai_hal" valueReference="15" causality="input" variability="continuous" description="Latent internal gain, core hall">
      <Real unit="W" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="intLatGai_eas" valueReference="16" causality="input" variability="continuous" description="Latent internal gain, east office">
      <Real unit="W" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="conHea_wes" valueReference="17" causality="input" variability="continuous" description="Heater control signal 0..1, west office">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="conHea_hal" valueReference="18" causality="input" variability="continuous" description="Heater control signal 0..1, core hall">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="conHea_eas" valueReference="19" causality="input" variability="continuous" description="Heater control signal 0..1, east office">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="conCoo_wes" valueReference="20" causality="input" variability="continuous" description="Cooler (heat pump) control signal 0..1, west office">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="conCoo_hal" valueReference="21" causality="input" variability="continuous" description="Cooler (heat pump) control signal 0..1, core hall">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="conCoo_eas" valueReference="22" causality="input" variability="continuous" description="Cooler (heat pump) control signal 0..1, east office">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="TZon_wes" valueReference="100" causality="output" variability="continuous" description="Air temperature, west office">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="TZon_hal" valueReference="101" causality="output" variability="continuous" description="Air temperature, core hall">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="TZon_eas" valueReference="102" causality="output" variability="continuous" description="Air temperature, east office">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="PHea_wes" valueReference="103" causality="output" variability="continuous" description="Heater electric power, west office">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="PHea_hal" valueReference="104" causality="output" variability="continuous" description="Heater electric power, core hall">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="PHea_eas" valueReference="105" causality="output" variability="continuous" description="Heater electric power, east office">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="PTot" valueReference="106" causality="output" variability="continuous" description="Total electric power of the three heaters and three coolers">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="PCoo_wes" valueReference="107" causality="output" variability="continuous" description="Cooler electric power, west office">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="PCoo_hal" valueReference="108" causality="output" variability="continuous" description="Cooler electric power, core hall">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="PCoo_eas" valueReference="109" causality="output" variability="continuous" description="Cooler electric power, east office">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="XZon_wes" valueReference="200" causality="local" variability="continuous" initial="calculated" description="Air humidity ratio [kg water/kg dry air], west office">
      <Real />
    </ScalarVariable>
    <ScalarVariable name="XZon_hal" valueReference="201" causality="local" variability="continuous" initial="calculated" description="Air humidity ratio [kg water/kg dry air], core hall">
      <Real />
    </ScalarVariable>
    <ScalarVariable name="XZon_eas" valueReference="202" causality="local" variability="continuous" initial="calculated" description="Air humidity ratio [kg water/kg dry air], east office">
      <Real />
    </ScalarVariable>
    <ScalarVariable name="QHea_wes" valueReference="203" causality="local" variability="continuous" initial="calculated" description="Heat delivered by the heater, west office">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="QHea_hal" valueReference="204" causality="local" variability="continuous" initial="calculated" description="Heat delivered by the heater, core hall">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="QHea_eas" valueReference="205" causality="local" variability="continuous" initial="calculated" description="Heat delivered by the heater, east office">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="HFac_wes" valueReference="206" causality="local" variability="continuous" initial="calculated" description="Total irradiance on the west facade of the west office">
      <Real unit="W/m2"/>
    </ScalarVariable>
    <ScalarVariable name="HFac_hal" valueReference="207" causality="local" variability="continuous" initial="calculated" description="Total irradiance on the north facade of the core hall">
      <Real unit="W/m2"/>
    </ScalarVariable>
    <ScalarVariable name="HFac_eas" valueReference="208" causality="local" variability="continuous" initial="calculated" description="Total irradiance on the east facade of the east office">
      <Real unit="W/m2"/>
    </ScalarVariable>
    <ScalarVariable name="QCoo_wes" valueReference="209" causality="local" variability="continuous" initial="calculated" description="Heat removed by the cooler, west office">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="QCoo_hal" valueReference="210" causality="local" variability="continuous" initial="calculated" description="Heat removed by the cooler, core hall">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="QCoo_eas" valueReference="211" causality="local" variability="continuous" initial="calculated" description="Heat removed by the cooler, east office">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="COPCoo" valueReference="212" causality="local" variability="continuous" initial="calculated" description="Cooling COP of the heat pumps at the outdoor temperature">
      <Real />
    </ScalarVariable>
    <ScalarVariable name="lat" valueReference="300" causality="parameter" variability="fixed" initial="exact" description="Latitude (north positive)">
      <Real unit="deg" start="41.98"/>
    </ScalarVariable>
    <ScalarVariable name="lon" valueReference="301" causality="parameter" variability="fixed" initial="exact" description="Longitude (east positive)">
      <Real unit="deg" start="-87.92"/>
    </ScalarVariable>
    <ScalarVariable name="timZon" valueReference="302" causality="parameter" variability="fixed" initial="exact" description="Time zone offset of local standard time from UTC">
      <Real unit="s" start="-21600.0"/>
    </ScalarVariable>
    <ScalarVariable name="AFlo_wes" valueReference="303" causality="parameter" variability="fixed" initial="exact" description="Floor area, west office">
      <Real unit="m2" start="25.0"/>
    </ScalarVariable>
    <ScalarVariable name="AFlo_hal" valueReference="304" causality="parameter" variability="fixed" initial="exact" description="Floor area, core hall">
      <Real unit="m2" start="20.0"/>
    </ScalarVariable>
    <ScalarVariable name="AFlo_eas" valueReference="305" causality="parameter" variability="fixed" initial="exact" description="Floor area, east office">
      <Real unit="m2" start="25.0"/>
    </ScalarVariable>
    <ScalarVariable name="hRoo" valueReference="306" causality="parameter" variability="fixed" initial="exact" description="Room height">
      <Real unit="m" start="3.0"/>
    </ScalarVariable>
    <ScalarVariable name="AWal_wes" valueReference="307" causality="parameter" variability="fixed" initial="exact" description="Gross exterior wall area (west facade), west office">
      <Real unit="m2" start="15.0"/>
    </ScalarVariable>
    <ScalarVariable name="AWal_hal" valueReference="308" causality="parameter" variability="fixed" initial="exact" description="Gross exterior wall area (north facade), core hall">
      <Real unit="m2" start="12.0"/>
    </ScalarVariable>
    <ScalarVariable name="AWal_eas" valueReference="309" causality="parameter" variability="fixed" initial="exact" description="Gross exterior wall area (east facade), east office">
      <Real unit="m2" start="15.0"/>
    </ScalarVariable>
    <ScalarVariable name="AWin_wes" valueReference="310" causality="parameter" variability="fixed" initial="exact" description="Window area in the west facade">
      <Real unit="m2" start="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="AWin_eas" valueReference="311" causality="parameter" variability="fixed" initial="exact" description="Window area in the east facade">
      <Real unit="m2" start="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="APar" valueReference="312" causality="parameter" variability="fixed" initial="exact" description="Area of each partition between an office and the hall">
      <Real unit="m2" start="15.0"/>
    </ScalarVariable>
    <ScalarVariable name="dInsWal" valueReference="313" causality="parameter" variability="fixed" initial="exact" description="Insulation thickness of the exterior walls">
      <Real unit="m" start="0.08"/>
    </ScalarVariable>
    <ScalarVariable name="dInsRoo" valueReference="314" causality="parameter" variability="fixed" initial="exact" description="Insulation thickness of the roof">
      <Real unit="m" start="0.15"/>
    </ScalarVariable>
    <ScalarVariable name="dInsSla" valueReference="315" causality="parameter" variability="fixed" initial="exact" description="Insulation thickness under the floor slab">
      <Real unit="m" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="kIns" valueReference="316" causality="parameter" variability="fixed" initial="exact" description="Thermal conductivity of the insulation">
      <Real unit="W/(m.K)" start="0.04"/>
    </ScalarVariable>
    <ScalarVariable name="UWin" valueReference="317" causality="parameter" variability="fixed" initial="exact" description="Window U-value (including both surface films)">
      <Real unit="W/(m2.K)" start="1.8"/>
    </ScalarVariable>
    <ScalarVariable name="gWin" valueReference="318" causality="parameter" variability="fixed" initial="exact" description="Window solar heat gain coefficient at normal incidence">
      <Real start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="absWal" valueReference="319" causality="parameter" variability="fixed" initial="exact" description="Solar absorptance of the exterior wall surface">
      <Real start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="absRoo" valueReference="320" causality="parameter" variability="fixed" initial="exact" description="Solar absorptance of the roof surface">
      <Real start="0.7"/>
    </ScalarVariable>
    <ScalarVariable name="epsExt" valueReference="321" causality="parameter" variability="fixed" initial="exact" description="Long-wave emissivity of exterior surfaces">
      <Real start="0.9"/>
    </ScalarVariable>
    <ScalarVariable name="rhoGro" valueReference="322" causality="parameter" variability="fixed" initial="exact" description="Ground reflectance">
      <Real start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="hIn" valueReference="323" causality="parameter" variability="fixed" initial="exact" description="Combined interior surface coefficient">
      <Real unit="W/(m2.K)" start="7.7"/>
    </ScalarVariable>
    <ScalarVariable name="cFur" valueReference="324" causality="parameter" variability="fixed" initial="exact" description="Furniture heat capacity per floor area">
      <Real unit="J/(m2.K)" start="15000.0"/>
    </ScalarVariable>
    <ScalarVariable name="fSolFlo" valueReference="325" causality="parameter" variability="fixed" initial="exact" description="Fraction of transmitted solar absorbed by the floor">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="ach_wes" valueReference="326" causality="parameter" variability="fixed" initial="exact" description="Infiltration air changes at zero wind, west office">
      <Real unit="1/h" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="ach_hal" valueReference="327" causality="parameter" variability="fixed" initial="exact" description="Infiltration air changes at zero wind, core hall">
      <Real unit="1/h" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="ach_eas" valueReference="328" causality="parameter" variability="fixed" initial="exact" description="Infiltration air changes at zero wind, east office">
      <Real unit="1/h" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="achWin" valueReference="329" causality="parameter" variability="fixed" initial="exact" description="Extra infiltration air changes per m/s of wind speed">
      <Real unit="s/(m.h)" start="0.03"/>
    </ScalarVariable>
    <ScalarVariable name="VDoo" valueReference="330" causality="parameter" variability="fixed" initial="exact" description="Air exchange through each door between an office and the hall">
      <Real unit="m3/s" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="TGro" valueReference="331" causality="parameter" variability="fixed" initial="exact" description="Deep ground temperature under the slab">
      <Real unit="K" start="283.15"/>
    </ScalarVariable>
    <ScalarVariable name="QHeaMax_wes" valueReference="332" causality="parameter" variability="fixed" initial="exact" description="Heater capacity, west office">
      <Real unit="W" start="1850.0"/>
    </ScalarVariable>
    <ScalarVariable name="QHeaMax_hal" valueReference="333" causality="parameter" variability="fixed" initial="exact" description="Heater capacity, core hall">
      <Real unit="W" start="1070.0"/>
    </ScalarVariable>
    <ScalarVariable name="QHeaMax_eas" valueReference="334" causality="parameter" variability="fixed" initial="exact" description="Heater capacity, east office">
      <Real unit="W" start="1850.0"/>
    </ScalarVariable>
    <ScalarVariable name="etaHea" valueReference="335" causality="parameter" variability="fixed" initial="exact" description="Heater efficiency (heat delivered / electric power)">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="TZon_wes_start" valueReference="336" causality="parameter" variability="fixed" initial="exact" description="Initial air temperature, west office">
      <Real unit="K" start="294.15"/>
    </ScalarVariable>
    <ScalarVariable name="TZon_hal_start" valueReference="337" causality="parameter" variability="fixed" initial="exact" description="Initial air temperature, core hall">
      <Real unit="K" start="294.15"/>
    </ScalarVariable>
    <ScalarVariable name="TZon_eas_start" valueReference="338" causality="parameter" variability="fixed" initial="exact" description="Initial air temperature, east office">
      <Real unit="K" start="294.15"/>
    </ScalarVariable>
    <ScalarVariable name="dtMax" valueReference="339" causality="parameter" variability="fixed" initial="exact" description="Largest internal RK4 step of the co-simulation solver">
      <Real unit="s" start="60.0"/>
    </ScalarVariable>
    <ScalarVariable name="QCooMax_wes" valueReference="340" causality="parameter" variability="fixed" initial="exact" description="Cooling capacity (heat removed), west office">
      <Real unit="W" start="1580.0"/>
    </ScalarVariable>
    <ScalarVariable name="QCooMax_hal" valueReference="341" causality="parameter" variability="fixed" initial="exact" description="Cooling capacity (heat removed), core hall">
      <Real unit="W" start="290.0"/>
    </ScalarVariable>
    <ScalarVariable name="QCooMax_eas" valueReference="342" causality="parameter" variability="fixed" initial="exact" description="Cooling capacity (heat removed), east office">
      <Real unit="W" start="1320.0"/>
    </ScalarVariable>
    <ScalarVariable name="etaCarCoo" valueReference="343" causality="parameter" variability="fixed" initial="exact" description="Cooling COP as a fraction of the Carnot COP TEvaCoo / lift">
      <Real start="0.45"/>
    </ScalarVariable>
    <ScalarVariable name="TEvaCoo" valueReference="344" causality="parameter" variability="fixed" initial="exact" description="Evaporating temperature of the cooling heat pumps">
      <Real unit="K" start="283.15"/>
    </ScalarVariable>
    <ScalarVariable name="dTConCoo" valueReference="345" causality="parameter" variability="fixed" initial="exact" description="Condensing temperature above the outdoor air temperature">
      <Real unit="K" start="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="dTLifMinCoo" valueReference="346" causality="parameter" variability="fixed" initial="exact" description="Smallest temperature lift (caps the COP in mild weather)">
      <Real unit="K" start="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TAir" valueReference="1000" causality="local" variability="continuous" initial="calculated" description="Air temperature, west office">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TWal[1]" valueReference="1001" causality="local" variability="continuous" initial="calculated" description="Exterior wall node 1 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TWal[2]" valueReference="1002" causality="local" variability="continuous" initial="calculated" description="Exterior wall node 2 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TWal[3]" valueReference="1003" causality="local" variability="continuous" initial="calculated" description="Exterior wall node 3 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TWal[4]" valueReference="1004" causality="local" variability="continuous" initial="calculated" description="Exterior wall node 4 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TRoo[1]" valueReference="1005" causality="local" variability="continuous" initial="calculated" description="Roof node 1 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TRoo[2]" valueReference="1006" causality="local" variability="continuous" initial="calculated" description="Roof node 2 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TRoo[3]" valueReference="1007" causality="local" variability="continuous" initial="calculated" description="Roof node 3 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TSla[1]" valueReference="1008" causality="local" variability="continuous" initial="calculated" description="Floor slab node 1 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TSla[2]" valueReference="1009" causality="local" variability="continuous" initial="calculated" description="Floor slab node 2 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TSla[3]" valueReference="1010" causality="local" variability="continuous" initial="calculated" description="Floor slab node 3 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TSla[4]" valueReference="1011" causality="local" variability="continuous" initial="calculated" description="Floor slab node 4 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TSla[5]" valueReference="1012" causality="local" variability="continuous" initial="calculated" description="Floor slab node 5 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.TFur" valueReference="1013" causality="local" variability="continuous" initial="calculated" description="Furniture, west office">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="wes.XAir" valueReference="1014" causality="local" variability="continuous" initial="calculated" description="Air humidity ratio, west office">
      <Real />
    </ScalarVariable>
    <ScalarVariable name="hal.TAir" valueReference="1015" causality="local" variability="continuous" initial="calculated" description="Air temperature, core hall">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TWal[1]" valueReference="1016" causality="local" variability="continuous" initial="calculated" description="Exterior wall node 1 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TWal[2]" valueReference="1017" causality="local" variability="continuous" initial="calculated" description="Exterior wall node 2 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TWal[3]" valueReference="1018" causality="local" variability="continuous" initial="calculated" description="Exterior wall node 3 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TWal[4]" valueReference="1019" causality="local" variability="continuous" initial="calculated" description="Exterior wall node 4 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TRoo[1]" valueReference="1020" causality="local" variability="continuous" initial="calculated" description="Roof node 1 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TRoo[2]" valueReference="1021" causality="local" variability="continuous" initial="calculated" description="Roof node 2 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TRoo[3]" valueReference="1022" causality="local" variability="continuous" initial="calculated" description="Roof node 3 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TSla[1]" valueReference="1023" causality="local" variability="continuous" initial="calculated" description="Floor slab node 1 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TSla[2]" valueReference="1024" causality="local" variability="continuous" initial="calculated" description="Floor slab node 2 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TSla[3]" valueReference="1025" causality="local" variability="continuous" initial="calculated" description="Floor slab node 3 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TSla[4]" valueReference="1026" causality="local" variability="continuous" initial="calculated" description="Floor slab node 4 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TSla[5]" valueReference="1027" causality="local" variability="continuous" initial="calculated" description="Floor slab node 5 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.TFur" valueReference="1028" causality="local" variability="continuous" initial="calculated" description="Furniture, core hall">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="hal.XAir" valueReference="1029" causality="local" variability="continuous" initial="calculated" description="Air humidity ratio, core hall">
      <Real />
    </ScalarVariable>
    <ScalarVariable name="eas.TAir" valueReference="1030" causality="local" variability="continuous" initial="calculated" description="Air temperature, east office">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TWal[1]" valueReference="1031" causality="local" variability="continuous" initial="calculated" description="Exterior wall node 1 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TWal[2]" valueReference="1032" causality="local" variability="continuous" initial="calculated" description="Exterior wall node 2 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TWal[3]" valueReference="1033" causality="local" variability="continuous" initial="calculated" description="Exterior wall node 3 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TWal[4]" valueReference="1034" causality="local" variability="continuous" initial="calculated" description="Exterior wall node 4 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TRoo[1]" valueReference="1035" causality="local" variability="continuous" initial="calculated" description="Roof node 1 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TRoo[2]" valueReference="1036" causality="local" variability="continuous" initial="calculated" description="Roof node 2 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TRoo[3]" valueReference="1037" causality="local" variability="continuous" initial="calculated" description="Roof node 3 (1 = outside)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TSla[1]" valueReference="1038" causality="local" variability="continuous" initial="calculated" description="Floor slab node 1 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TSla[2]" valueReference="1039" causality="local" variability="continuous" initial="calculated" description="Floor slab node 2 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TSla[3]" valueReference="1040" causality="local" variability="continuous" initial="calculated" description="Floor slab node 3 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TSla[4]" valueReference="1041" causality="local" variability="continuous" initial="calculated" description="Floor slab node 4 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TSla[5]" valueReference="1042" causality="local" variability="continuous" initial="calculated" description="Floor slab node 5 (1 = top)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.TFur" valueReference="1043" causality="local" variability="continuous" initial="calculated" description="Furniture, east office">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="eas.XAir" valueReference="1044" causality="local" variability="continuous" initial="calculated" description="Air humidity ratio, east office">
      <Real />
    </ScalarVariable>
    <ScalarVariable name="par_wes.T[1]" valueReference="1045" causality="local" variability="continuous" initial="calculated" description="Partition wes-hall node 1 (1 = wes side)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="par_wes.T[2]" valueReference="1046" causality="local" variability="continuous" initial="calculated" description="Partition wes-hall node 2 (1 = wes side)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="par_eas.T[1]" valueReference="1047" causality="local" variability="continuous" initial="calculated" description="Partition eas-hall node 1 (1 = eas side)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="par_eas.T[2]" valueReference="1048" causality="local" variability="continuous" initial="calculated" description="Partition eas-hall node 2 (1 = eas side)">
      <Real unit="K"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TAir)" valueReference="2000" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TAir [K/s]">
      <Real unit="K/s" derivative="94"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TWal[1])" valueReference="2001" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TWal[1] [K/s]">
      <Real unit="K/s" derivative="95"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TWal[2])" valueReference="2002" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TWal[2] [K/s]">
      <Real unit="K/s" derivative="96"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TWal[3])" valueReference="2003" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TWal[3] [K/s]">
      <Real unit="K/s" derivative="97"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TWal[4])" valueReference="2004" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TWal[4] [K/s]">
      <Real unit="K/s" derivative="98"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TRoo[1])" valueReference="2005" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TRoo[1] [K/s]">
      <Real unit="K/s" derivative="99"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TRoo[2])" valueReference="2006" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TRoo[2] [K/s]">
      <Real unit="K/s" derivative="100"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TRoo[3])" valueReference="2007" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TRoo[3] [K/s]">
      <Real unit="K/s" derivative="101"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TSla[1])" valueReference="2008" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TSla[1] [K/s]">
      <Real unit="K/s" derivative="102"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TSla[2])" valueReference="2009" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TSla[2] [K/s]">
      <Real unit="K/s" derivative="103"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TSla[3])" valueReference="2010" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TSla[3] [K/s]">
      <Real unit="K/s" derivative="104"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TSla[4])" valueReference="2011" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TSla[4] [K/s]">
      <Real unit="K/s" derivative="105"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TSla[5])" valueReference="2012" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TSla[5] [K/s]">
      <Real unit="K/s" derivative="106"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.TFur)" valueReference="2013" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.TFur [K/s]">
      <Real unit="K/s" derivative="107"/>
    </ScalarVariable>
    <ScalarVariable name="der(wes.XAir)" valueReference="2014" causality="local" variability="continuous" initial="calculated" description="Time derivative of wes.XAir [1/s]">
      <Real unit="1/s" derivative="108"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TAir)" valueReference="2015" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TAir [K/s]">
      <Real unit="K/s" derivative="109"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TWal[1])" valueReference="2016" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TWal[1] [K/s]">
      <Real unit="K/s" derivative="110"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TWal[2])" valueReference="2017" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TWal[2] [K/s]">
      <Real unit="K/s" derivative="111"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TWal[3])" valueReference="2018" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TWal[3] [K/s]">
      <Real unit="K/s" derivative="112"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TWal[4])" valueReference="2019" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TWal[4] [K/s]">
      <Real unit="K/s" derivative="113"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TRoo[1])" valueReference="2020" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TRoo[1] [K/s]">
      <Real unit="K/s" derivative="114"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TRoo[2])" valueReference="2021" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TRoo[2] [K/s]">
      <Real unit="K/s" derivative="115"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TRoo[3])" valueReference="2022" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TRoo[3] [K/s]">
      <Real unit="K/s" derivative="116"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TSla[1])" valueReference="2023" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TSla[1] [K/s]">
      <Real unit="K/s" derivative="117"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TSla[2])" valueReference="2024" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TSla[2] [K/s]">
      <Real unit="K/s" derivative="118"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TSla[3])" valueReference="2025" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TSla[3] [K/s]">
      <Real unit="K/s" derivative="119"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TSla[4])" valueReference="2026" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TSla[4] [K/s]">
      <Real unit="K/s" derivative="120"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TSla[5])" valueReference="2027" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TSla[5] [K/s]">
      <Real unit="K/s" derivative="121"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.TFur)" valueReference="2028" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.TFur [K/s]">
      <Real unit="K/s" derivative="122"/>
    </ScalarVariable>
    <ScalarVariable name="der(hal.XAir)" valueReference="2029" causality="local" variability="continuous" initial="calculated" description="Time derivative of hal.XAir [1/s]">
      <Real unit="1/s" derivative="123"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TAir)" valueReference="2030" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TAir [K/s]">
      <Real unit="K/s" derivative="124"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TWal[1])" valueReference="2031" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TWal[1] [K/s]">
      <Real unit="K/s" derivative="125"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TWal[2])" valueReference="2032" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TWal[2] [K/s]">
      <Real unit="K/s" derivative="126"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TWal[3])" valueReference="2033" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TWal[3] [K/s]">
      <Real unit="K/s" derivative="127"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TWal[4])" valueReference="2034" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TWal[4] [K/s]">
      <Real unit="K/s" derivative="128"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TRoo[1])" valueReference="2035" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TRoo[1] [K/s]">
      <Real unit="K/s" derivative="129"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TRoo[2])" valueReference="2036" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TRoo[2] [K/s]">
      <Real unit="K/s" derivative="130"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TRoo[3])" valueReference="2037" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TRoo[3] [K/s]">
      <Real unit="K/s" derivative="131"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TSla[1])" valueReference="2038" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TSla[1] [K/s]">
      <Real unit="K/s" derivative="132"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TSla[2])" valueReference="2039" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TSla[2] [K/s]">
      <Real unit="K/s" derivative="133"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TSla[3])" valueReference="2040" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TSla[3] [K/s]">
      <Real unit="K/s" derivative="134"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TSla[4])" valueReference="2041" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TSla[4] [K/s]">
      <Real unit="K/s" derivative="135"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TSla[5])" valueReference="2042" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TSla[5] [K/s]">
      <Real unit="K/s" derivative="136"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.TFur)" valueReference="2043" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.TFur [K/s]">
      <Real unit="K/s" derivative="137"/>
    </ScalarVariable>
    <ScalarVariable name="der(eas.XAir)" valueReference="2044" causality="local" variability="continuous" initial="calculated" description="Time derivative of eas.XAir [1/s]">
      <Real unit="1/s" derivative="138"/>
    </ScalarVariable>
    <ScalarVariable name="der(par_wes.T[1])" valueReference="2045" causality="local" variability="continuous" initial="calculated" description="Time derivative of par_wes.T[1] [K/s]">
      <Real unit="K/s" derivative="139"/>
    </ScalarVariable>
    <ScalarVariable name="der(par_wes.T[2])" valueReference="2046" causality="local" variability="continuous" initial="calculated" description="Time derivative of par_wes.T[2] [K/s]">
      <Real unit="K/s" derivative="140"/>
    </ScalarVariable>
    <ScalarVariable name="der(par_eas.T[1])" valueReference="2047" causality="local" variability="continuous" initial="calculated" description="Time derivative of par_eas.T[1] [K/s]">
      <Real unit="K/s" derivative="141"/>
    </ScalarVariable>
    <ScalarVariable name="der(par_eas.T[2])" valueReference="2048" causality="local" variability="continuous" initial="calculated" description="Time derivative of par_eas.T[2] [K/s]">
      <Real unit="K/s" derivative="142"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
    </Outputs>
    <Derivatives>
      <Unknown index="143"/>
      <Unknown index="144"/>
      <Unknown index="145"/>
      <Unknown index="146"/>
      <Unknown index="147"/>
      <Unknown index="148"/>
      <Unknown index="149"/>
      <Unknown index="150"/>
      <Unknown index="151"/>
      <Unknown index="152"/>
      <Unknown index="153"/>
      <Unknown index="154"/>
      <Unknown index="155"/>
      <Unknown index="156"/>
      <Unknown index="157"/>
      <Unknown index="158"/>
      <Unknown index="159"/>
      <Unknown index="160"/>
      <Unknown index="161"/>
      <Unknown index="162"/>
      <Unknown index="163"/>
      <Unknown index="164"/>
      <Unknown index="165"/>
      <Unknown index="166"/>
      <Unknown index="167"/>
      <Unknown index="168"/>
      <Unknown index="169"/>
      <Unknown index="170"/>
      <Unknown index="171"/>
      <Unknown index="172"/>
      <Unknown index="173"/>
      <Unknown index="174"/>
      <Unknown index="175"/>
      <Unknown index="176"/>
      <Unknown index="177"/>
      <Unknown index="178"/>
      <Unknown index="179"/>
      <Unknown index="180"/>
      <Unknown index="181"/>
      <Unknown index="182"/>
      <Unknown index="183"/>
      <Unknown index="184"/>
      <Unknown index="185"/>
      <Unknown index="186"/>
      <Unknown index="187"/>
      <Unknown index="188"/>
      <Unknown index="189"/>
      <Unknown index="190"/>
      <Unknown index="191"/>
    </Derivatives>
    <InitialUnknowns>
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
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
      <Unknown index="102"/>
      <Unknown index="103"/>
      <Unknown index="104"/>
      <Unknown index="105"/>
      <Unknown index="106"/>
      <Unknown index="107"/>
      <Unknown index="108"/>
      <Unknown index="109"/>
      <Unknown index="110"/>
      <Unknown index="111"/>
      <Unknown index="112"/>
      <Unknown index="113"/>
      <Unknown index="114"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="122"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="125"/>
      <Unknown index="126"/>
      <Unknown index="127"/>
      <Unknown index="128"/>
      <Unknown index="129"/>
      <Unknown index="130"/>
      <Unknown index="131"/>
      <Unknown index="132"/>
      <Unknown index="133"/>
      <Unknown index="134"/>
      <Unknown index="135"/>
      <Unknown index="136"/>
      <Unknown index="137"/>
      <Unknown index="138"/>
      <Unknown index="139"/>
      <Unknown index="140"/>
      <Unknown index="141"/>
      <Unknown index="142"/>
      <Unknown index="143"/>
      <Unknown index="144"/>
      <Unknown index="145"/>
      <Unknown index="146"/>
      <Unknown index="147"/>
      <Unknown index="148"/>
      <Unknown index="149"/>
      <Unknown index="150"/>
      <Unknown index="151"/>
      <Unknown index="152"/>
      <Unknown index="153"/>
      <Unknown index="154"/>
      <Unknown index="155"/>
      <Unknown index="156"/>
      <Unknown index="157"/>
      <Unknown index="158"/>
      <Unknown index="159"/>
      <Unknown index="160"/>
      <Unknown index="161"/>
      <Unknown index="162"/>
      <Unknown index="163"/>
      <Unknown index="164"/>
      <Unknown index="165"/>
      <Unknown index="166"/>
      <Unknown index="167"/>
      <Unknown index="168"/>
      <Unknown index="169"/>
      <Unknown index="170"/>
      <Unknown index="171"/>
      <Unknown index="172"/>
      <Unknown index="173"/>
      <Unknown index="174"/>
      <Unknown index="175"/>
      <Unknown index="176"/>
      <Unknown index="177"/>
      <Unknown index="178"/>
      <Unknown index="179"/>
      <Unknown index="180"/>
      <Unknown index="181"/>
      <Unknown index="182"/>
      <Unknown index="183"/>
      <Unknown index="184"/>
      <Unknown index="185"/>
      <Unknown index="186"/>
      <Unknown index="187"/>
      <Unknown index="188"/>
      <Unknown index="189"/>
      <Unknown index="190"/>
      <Unknown index="191"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
