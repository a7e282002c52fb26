model HeatPumpRoom "one room heated by a heat pump whose COP falls as the room warms"
  parameter Real C_z1(unit="J/K") = 2.0e6 "heat capacity of the room";
  parameter Real R_z1(unit="K/W") = 0.01 "room to outdoor air";
  parameter Real PMax_z1(unit="W") = 1500 "heat pump electric capacity";
  parameter Real cop0(unit="1") = 3.5 "COP at 20 degC";
  parameter Real dTCop(unit="K") = 23.333333333333332 "room warming above 20 degC that would take the COP to zero";
  input Real conHea_z1(min=0, max=1) "compressor signal";
  input Real weaTDryBul "outdoor air";
  Real TZon_z1(start=294.15) "room air";
  Real COP "coefficient of performance";
  output Real PHea_z1 "electric power";
equation
  COP = cop0*(1 - (TZon_z1 - 293.15)/dTCop);
  PHea_z1 = PMax_z1*conHea_z1;
  der(TZon_z1) = ((weaTDryBul - TZon_z1)/R_z1 + COP*PHea_z1)/C_z1;
end HeatPumpRoom;
