<?xml version="1.0" encoding="UTF-8"?>
<!-- Background demand for the arterial, one hour (0..3600 s), every origin-destination
     pair without U-turns (6 origins x 5 destinations), plus a through-truck flow each way.
     Arterial approaches: W 360 veh/h, E 360 veh/h (each 330 veh/h of the mix plus 30 veh/h
     of through trucks, the first departing at t = 0, one every 120 s); each cross-street
     approach 100 veh/h. Mix: 72 % cars, 12 % vans, 10 % trucks, 6 % buses, so about 17 %
     of the arterial's vehicles are 12 m trucks (63 of 360 veh/h) and 5 % buses. Heights are real: trucks and buses
     occlude signal heads in rendering. -->
<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">
    <vType id="car" vClass="passenger" length="4.5" width="1.8" height="1.5" color="0.7,0.7,0.75"/>
    <vType id="van" vClass="delivery" length="5.5" width="2.0" height="2.4" color="0.9,0.9,0.9"/>
    <vType id="truck" vClass="truck" length="12.0" width="2.5" height="3.8" accel="1.2" decel="4.0" maxSpeed="25"/>
    <vType id="bus" vClass="bus" length="12.0" width="2.55" height="3.2" accel="1.2" decel="4.0"/>
    <vTypeDistribution id="mix" vTypes="car van truck bus" probabilities="0.72 0.12 0.10 0.06"/>

    <!-- from W (360 veh/h, of which 30 veh/h W_E trucks) -->
    <flow id="W_E"    type="mix" begin="0" end="3600" from="W_J1"   to="J2_E"   vehsPerHour="270" departLane="best" departSpeed="max"/>
    <flow id="W_N1"   type="mix" begin="0" end="3600" from="W_J1"   to="J1_N1"  vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="W_S1"   type="mix" begin="0" end="3600" from="W_J1"   to="J1_S1"  vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="W_N2"   type="mix" begin="0" end="3600" from="W_J1"   to="J2_N2"  vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="W_S2"   type="mix" begin="0" end="3600" from="W_J1"   to="J2_S2"  vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="W_E_truck" type="truck" begin="0" end="3600" from="W_J1" to="J2_E" vehsPerHour="30" departLane="best" departSpeed="max"/>

    <!-- from E (360 veh/h, of which 30 veh/h E_W trucks) -->
    <flow id="E_W"    type="mix" begin="0" end="3600" from="E_J2"   to="J1_W"   vehsPerHour="270" departLane="best" departSpeed="max"/>
    <flow id="E_N1"   type="mix" begin="0" end="3600" from="E_J2"   to="J1_N1"  vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="E_S1"   type="mix" begin="0" end="3600" from="E_J2"   to="J1_S1"  vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="E_N2"   type="mix" begin="0" end="3600" from="E_J2"   to="J2_N2"  vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="E_S2"   type="mix" begin="0" end="3600" from="E_J2"   to="J2_S2"  vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="E_W_truck" type="truck" begin="0" end="3600" from="E_J2" to="J1_W" vehsPerHour="30" departLane="best" departSpeed="max"/>

    <!-- from N1 (100 veh/h) -->
    <flow id="N1_W"   type="mix" begin="0" end="3600" from="N1_J1"  to="J1_W"   vehsPerHour="25"  departLane="best" departSpeed="max"/>
    <flow id="N1_E"   type="mix" begin="0" end="3600" from="N1_J1"  to="J2_E"   vehsPerHour="25"  departLane="best" departSpeed="max"/>
    <flow id="N1_S1"  type="mix" begin="0" end="3600" from="N1_J1"  to="J1_S1"  vehsPerHour="40"  departLane="best" departSpeed="max"/>
    <flow id="N1_N2"  type="mix" begin="0" end="3600" from="N1_J1"  to="J2_N2"  vehsPerHour="5"   departLane="best" departSpeed="max"/>
    <flow id="N1_S2"  type="mix" begin="0" end="3600" from="N1_J1"  to="J2_S2"  vehsPerHour="5"   departLane="best" departSpeed="max"/>

    <!-- from S1 (100 veh/h) -->
    <flow id="S1_W"   type="mix" begin="0" end="3600" from="S1_J1"  to="J1_W"   vehsPerHour="25"  departLane="best" departSpeed="max"/>
    <flow id="S1_E"   type="mix" begin="0" end="3600" from="S1_J1"  to="J2_E"   vehsPerHour="25"  departLane="best" departSpeed="max"/>
    <flow id="S1_N1"  type="mix" begin="0" end="3600" from="S1_J1"  to="J1_N1"  vehsPerHour="40"  departLane="best" departSpeed="max"/>
    <flow id="S1_N2"  type="mix" begin="0" end="3600" from="S1_J1"  to="J2_N2"  vehsPerHour="5"   departLane="best" departSpeed="max"/>
    <flow id="S1_S2"  type="mix" begin="0" end="3600" from="S1_J1"  to="J2_S2"  vehsPerHour="5"   departLane="best" departSpeed="max"/>

    <!-- from N2 (100 veh/h) -->
    <flow id="N2_W"   type="mix" begin="0" end="3600" from="N2_J2"  to="J1_W"   vehsPerHour="25"  departLane="best" departSpeed="max"/>
    <flow id="N2_E"   type="mix" begin="0" end="3600" from="N2_J2"  to="J2_E"   vehsPerHour="25"  departLane="best" departSpeed="max"/>
    <flow id="N2_S2"  type="mix" begin="0" end="3600" from="N2_J2"  to="J2_S2"  vehsPerHour="40"  departLane="best" departSpeed="max"/>
    <flow id="N2_N1"  type="mix" begin="0" end="3600" from="N2_J2"  to="J1_N1"  vehsPerHour="5"   departLane="best" departSpeed="max"/>
    <flow id="N2_S1"  type="mix" begin="0" end="3600" from="N2_J2"  to="J1_S1"  vehsPerHour="5"   departLane="best" departSpeed="max"/>

    <!-- from S2 (100 veh/h) -->
    <flow id="S2_W"   type="mix" begin="0" end="3600" from="S2_J2"  to="J1_W"   vehsPerHour="25"  departLane="best" departSpeed="max"/>
    <flow id="S2_E"   type="mix" begin="0" end="3600" from="S2_J2"  to="J2_E"   vehsPerHour="25"  departLane="best" departSpeed="max"/>
    <flow id="S2_N2"  type="mix" begin="0" end="3600" from="S2_J2"  to="J2_N2"  vehsPerHour="40"  departLane="best" departSpeed="max"/>
    <flow id="S2_N1"  type="mix" begin="0" end="3600" from="S2_J2"  to="J1_N1"  vehsPerHour="5"   departLane="best" departSpeed="max"/>
    <flow id="S2_S1"  type="mix" begin="0" end="3600" from="S2_J2"  to="J1_S1"  vehsPerHour="5"   departLane="best" departSpeed="max"/>
</routes>
