model LBNL71T "lbnl71t RC network written by MPC Studio"
  parameter Real CAir_wes(unit="J/K") = 500000.0 "heat capacity of zone wes air and furniture";
  parameter Real CMas_wes(unit="J/K") = 5000000.0 "heat capacity of zone wes interior mass";
  parameter Real RMas_wes(unit="K/W") = 0.006666666666666667 "zone wes air to interior mass";
  parameter Real RInf_wes(unit="K/W") = 0.04 "windows and infiltration";
  parameter Real CWal_wes(unit="J/K") = 2500000.0 "heat capacity of zone wes's exterior wall";
  parameter Real RExt_wes(unit="K/W") = 0.04 "wall node to outdoor air";
  parameter Real RWal_wes(unit="K/W") = 0.02 "zone air to wall node";
  parameter Real aSol_wes(unit="m2") = 3.75 "solar aperture of zone wes's Wes windows (area times transmittance)";
  parameter Real CAir_hal(unit="J/K") = 400000.0 "heat capacity of zone hal air and furniture";
  parameter Real CMas_hal(unit="J/K") = 4000000.0 "heat capacity of zone hal interior mass";
  parameter Real RMas_hal(unit="K/W") = 0.008333333333333333 "zone hal air to interior mass";
  parameter Real RInf_hal(unit="K/W") = 0.05 "windows and infiltration";
  parameter Real RExt_hal(unit="K/W") = 0.1 "mass to outdoor air";
  parameter Real CAir_eas(unit="J/K") = 500000.0 "heat capacity of zone eas air and furniture";
  parameter Real CMas_eas(unit="J/K") = 5000000.0 "heat capacity of zone eas interior mass";
  parameter Real RMas_eas(unit="K/W") = 0.006666666666666667 "zone eas air to interior mass";
  parameter Real RInf_eas(unit="K/W") = 0.04 "windows and infiltration";
  parameter Real CWal_eas(unit="J/K") = 2500000.0 "heat capacity of zone eas's exterior wall";
  parameter Real RExt_eas(unit="K/W") = 0.04 "wall node to outdoor air";
  parameter Real RWal_eas(unit="K/W") = 0.02 "zone air to wall node";
  parameter Real aSol_eas(unit="m2") = 3.75 "solar aperture of zone eas's Eas windows (area times transmittance)";
  parameter Real RPar_wes_hal(unit="K/W") = 0.05 "partition wes-hal";
  parameter Real RPar_hal_eas(unit="K/W") = 0.05 "partition hal-eas";
  parameter Real QHeaMax_wes(unit="W") = 1850.0 "heater capacity of zone wes (known, not estimated)";
  parameter Real etaHea_wes(unit="1") = 1.0 "heater efficiency of zone wes";
  parameter Real QHeaMax_hal(unit="W") = 1070.0 "heater capacity of zone hal (known, not estimated)";
  parameter Real etaHea_hal(unit="1") = 1.0 "heater efficiency of zone hal";
  parameter Real QHeaMax_eas(unit="W") = 1850.0 "heater capacity of zone eas (known, not estimated)";
  parameter Real etaHea_eas(unit="1") = 1.0 "heater efficiency of zone eas";
  input Real conHea_wes(min=0.0, max=1.0);
  input Real conHea_hal(min=0.0, max=1.0);
  input Real conHea_eas(min=0.0, max=1.0);
  input Real weaTDryBul;
  input Real intConGai_wes;
  input Real intRadGai_wes;
  input Real weaHGloWes;
  input Real intConGai_hal;
  input Real intRadGai_hal;
  input Real intConGai_eas;
  input Real intRadGai_eas;
  input Real weaHGloEas;
  Real TZon_wes(start=293.15);
  Real TMas_wes(start=293.15);
  Real TWal_wes(start=293.15);
  Real TZon_hal(start=293.15);
  Real TMas_hal(start=293.15);
  Real TZon_eas(start=293.15);
  Real TMas_eas(start=293.15);
  Real TWal_eas(start=293.15);
  output Real PHea_wes;
  output Real PHea_hal;
  output Real PHea_eas;
equation
  der(TZon_wes) = (
      (TMas_wes - TZon_wes)/RMas_wes
      + (weaTDryBul - TZon_wes)/RInf_wes
      + (TWal_wes - TZon_wes)/RWal_wes
      + (TZon_hal - TZon_wes)/RPar_wes_hal
      + intConGai_wes
      + QHeaMax_wes*etaHea_wes*conHea_wes) / CAir_wes;
  der(TMas_wes) = (
      (TZon_wes - TMas_wes)/RMas_wes
      + intRadGai_wes
      + aSol_wes*weaHGloWes) / CMas_wes;
  der(TWal_wes) = (
      (weaTDryBul - TWal_wes)/RExt_wes
      + (TZon_wes - TWal_wes)/RWal_wes) / CWal_wes;
  der(TZon_hal) = (
      (TMas_hal - TZon_hal)/RMas_hal
      + (weaTDryBul - TZon_hal)/RInf_hal
      + (TZon_wes - TZon_hal)/RPar_wes_hal
      + (TZon_eas - TZon_hal)/RPar_hal_eas
      + intConGai_hal
      + QHeaMax_hal*etaHea_hal*conHea_hal) / CAir_hal;
  der(TMas_hal) = (
      (TZon_hal - TMas_hal)/RMas_hal
      + (weaTDryBul - TMas_hal)/RExt_hal
      + intRadGai_hal) / CMas_hal;
  der(TZon_eas) = (
      (TMas_eas - TZon_eas)/RMas_eas
      + (weaTDryBul - TZon_eas)/RInf_eas
      + (TWal_eas - TZon_eas)/RWal_eas
      + (TZon_hal - TZon_eas)/RPar_hal_eas
      + intConGai_eas
      + QHeaMax_eas*etaHea_eas*conHea_eas) / CAir_eas;
  der(TMas_eas) = (
      (TZon_eas - TMas_eas)/RMas_eas
      + intRadGai_eas
      + aSol_eas*weaHGloEas) / CMas_eas;
  der(TWal_eas) = (
      (weaTDryBul - TWal_eas)/RExt_eas
      + (TZon_eas - TWal_eas)/RWal_eas) / CWal_eas;
  PHea_wes = QHeaMax_wes*conHea_wes;
  PHea_hal = QHeaMax_hal*conHea_hal;
  PHea_eas = QHeaMax_eas*conHea_eas;
end LBNL71T;
