<?xml version="1.0" encoding="UTF-8"?>
<!-- Background demand for the corridor, one hour (0..3600 s), every origin-destination
     pair without U-turns (8 origins x 7 destinations).
     Arterial approaches: W 420 veh/h, E 400 veh/h; each cross-street approach 124 veh/h. -->
<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">
    <vType id="car" vClass="passenger" length="4.5" width="1.8" height="1.5" color="0.7,0.7,0.75"/>
    <vType id="van" vClass="delivery" length="5.5" width="2.0" height="2.4" color="0.9,0.9,0.9"/>
    <vType id="truck" vClass="truck" length="12.0" width="2.5" height="3.8" accel="1.2" decel="4.0" maxSpeed="25"/>
    <vType id="bus" vClass="bus" length="12.0" width="2.55" height="3.2" accel="1.2" decel="4.0"/>
    <vTypeDistribution id="mix" vTypes="car van truck bus" probabilities="0.72 0.12 0.10 0.06"/>

    <!-- from W (420 veh/h) -->
    <flow id="W_E"    type="mix" begin="0" end="3600" from="W_J1"   to="J3_E"  vehsPerHour="320" departLane="best" departSpeed="max"/>
    <flow id="W_N1"   type="mix" begin="0" end="3600" from="W_J1"   to="J1_N1" vehsPerHour="20"  departLane="best" departSpeed="max"/>
    <flow id="W_S1"   type="mix" begin="0" end="3600" from="W_J1"   to="J1_S1" vehsPerHour="20"  departLane="best" departSpeed="max"/>
    <flow id="W_N2"   type="mix" begin="0" end="3600" from="W_J1"   to="J2_N2" vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="W_S2"   type="mix" begin="0" end="3600" from="W_J1"   to="J2_S2" vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="W_N3"   type="mix" begin="0" end="3600" from="W_J1"   to="J3_N3" vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="W_S3"   type="mix" begin="0" end="3600" from="W_J1"   to="J3_S3" vehsPerHour="15"  departLane="best" departSpeed="max"/>

    <!-- from E (400 veh/h) -->
    <flow id="E_W"    type="mix" begin="0" end="3600" from="E_J3"   to="J1_W"  vehsPerHour="300" departLane="best" departSpeed="max"/>
    <flow id="E_N1"   type="mix" begin="0" end="3600" from="E_J3"   to="J1_N1" vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="E_S1"   type="mix" begin="0" end="3600" from="E_J3"   to="J1_S1" vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="E_N2"   type="mix" begin="0" end="3600" from="E_J3"   to="J2_N2" vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="E_S2"   type="mix" begin="0" end="3600" from="E_J3"   to="J2_S2" vehsPerHour="15"  departLane="best" departSpeed="max"/>
    <flow id="E_N3"   type="mix" begin="0" end="3600" from="E_J3"   to="J3_N3" vehsPerHour="20"  departLane="best" departSpeed="max"/>
    <flow id="E_S3"   type="mix" begin="0" end="3600" from="E_J3"   to="J3_S3" vehsPerHour="20"  departLane="best" departSpeed="max"/>

    <!-- from N1 (124 veh/h) -->
    <flow id="N1_W"   type="mix" begin="0" end="3600" from="N1_J1"  to="J1_W"  vehsPerHour="30"  departLane="best" departSpeed="max"/>
    <flow id="N1_E"   type="mix" begin="0" end="3600" from="N1_J1"  to="J3_E"  vehsPerHour="30"  departLane="best" departSpeed="max"/>
    <flow id="N1_S1"  type="mix" begin="0" end="3600" from="N1_J1"  to="J1_S1" vehsPerHour="40"  departLane="best" departSpeed="max"/>
    <flow id="N1_N2"  type="mix" begin="0" end="3600" from="N1_J1"  to="J2_N2" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="N1_S2"  type="mix" begin="0" end="3600" from="N1_J1"  to="J2_S2" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="N1_N3"  type="mix" begin="0" end="3600" from="N1_J1"  to="J3_N3" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="N1_S3"  type="mix" begin="0" end="3600" from="N1_J1"  to="J3_S3" vehsPerHour="6"   departLane="best" departSpeed="max"/>

    <!-- from S1 (124 veh/h) -->
    <flow id="S1_W"   type="mix" begin="0" end="3600" from="S1_J1"  to="J1_W"  vehsPerHour="30"  departLane="best" departSpeed="max"/>
    <flow id="S1_E"   type="mix" begin="0" end="3600" from="S1_J1"  to="J3_E"  vehsPerHour="30"  departLane="best" departSpeed="max"/>
    <flow id="S1_N1"  type="mix" begin="0" end="3600" from="S1_J1"  to="J1_N1" vehsPerHour="40"  departLane="best" departSpeed="max"/>
    <flow id="S1_N2"  type="mix" begin="0" end="3600" from="S1_J1"  to="J2_N2" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="S1_S2"  type="mix" begin="0" end="3600" from="S1_J1"  to="J2_S2" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="S1_N3"  type="mix" begin="0" end="3600" from="S1_J1"  to="J3_N3" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="S1_S3"  type="mix" begin="0" end="3600" from="S1_J1"  to="J3_S3" vehsPerHour="6"   departLane="best" departSpeed="max"/>

    <!-- from N2 (124 veh/h) -->
    <flow id="N2_W"   type="mix" begin="0" end="3600" from="N2_J2"  to="J1_W"  vehsPerHour="30"  departLane="best" departSpeed="max"/>
    <flow id="N2_E"   type="mix" begin="0" end="3600" from="N2_J2"  to="J3_E"  vehsPerHour="30"  departLane="best" departSpeed="max"/>
    <flow id="N2_N1"  type="mix" begin="0" end="3600" from="N2_J2"  to="J1_N1" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="N2_S1"  type="mix" begin="0" end="3600" from="N2_J2"  to="J1_S1" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="N2_S2"  type="mix" begin="0" end="3600" from="N2_J2"  to="J2_S2" vehsPerHour="40"  departLane="best" departSpeed="max"/>
    <flow id="N2_N3"  type="mix" begin="0" end="3600" from="N2_J2"  to="J3_N3" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="N2_S3"  type="mix" begin="0" end="3600" from="N2_J2"  to="J3_S3" vehsPerHour="6"   departLane="best" departSpeed="max"/>

    <!-- from S2 (124 veh/h) -->
    <flow id="S2_W"   type="mix" begin="0" end="3600" from="S2_J2"  to="J1_W"  vehsPerHour="30"  departLane="best" departSpeed="max"/>
    <flow id="S2_E"   type="mix" begin="0" end="3600" from="S2_J2"  to="J3_E"  vehsPerHour="30"  departLane="best" departSpeed="max"/>
    <flow id="S2_N1"  type="mix" begin="0" end="3600" from="S2_J2"  to="J1_N1" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="S2_S1"  type="mix" begin="0" end="3600" from="S2_J2"  to="J1_S1" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="S2_N2"  type="mix" begin="0" end="3600" from="S2_J2"  to="J2_N2" vehsPerHour="40"  departLane="best" departSpeed="max"/>
    <flow id="S2_N3"  type="mix" begin="0" end="3600" from="S2_J2"  to="J3_N3" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="S2_S3"  type="mix" begin="0" end="3600" from="S2_J2"  to="J3_S3" vehsPerHour="6"   departLane="best" departSpeed="max"/>

    <!-- from N3 (124 veh/h) -->
    <flow id="N3_W"   type="mix" begin="0" end="3600" from="N3_J3"  to="J1_W"  vehsPerHour="30"  departLane="best" departSpeed="max"/>
    <flow id="N3_E"   type="mix" begin="0" end="3600" from="N3_J3"  to="J3_E"  vehsPerHour="30"  departLane="best" departSpeed="max"/>
    <flow id="N3_N1"  type="mix" begin="0" end="3600" from="N3_J3"  to="J1_N1" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="N3_S1"  type="mix" begin="0" end="3600" from="N3_J3"  to="J1_S1" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="N3_N2"  type="mix" begin="0" end="3600" from="N3_J3"  to="J2_N2" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="N3_S2"  type="mix" begin="0" end="3600" from="N3_J3"  to="J2_S2" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="N3_S3"  type="mix" begin="0" end="3600" from="N3_J3"  to="J3_S3" vehsPerHour="40"  departLane="best" departSpeed="max"/>

    <!-- from S3 (124 veh/h) -->
    <flow id="S3_W"   type="mix" begin="0" end="3600" from="S3_J3"  to="J1_W"  vehsPerHour="30"  departLane="best" departSpeed="max"/>
    <flow id="S3_E"   type="mix" begin="0" end="3600" from="S3_J3"  to="J3_E"  vehsPerHour="30"  departLane="best" departSpeed="max"/>
    <flow id="S3_N1"  type="mix" begin="0" end="3600" from="S3_J3"  to="J1_N1" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="S3_S1"  type="mix" begin="0" end="3600" from="S3_J3"  to="J1_S1" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="S3_N2"  type="mix" begin="0" end="3600" from="S3_J3"  to="J2_N2" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="S3_S2"  type="mix" begin="0" end="3600" from="S3_J3"  to="J2_S2" vehsPerHour="6"   departLane="best" departSpeed="max"/>
    <flow id="S3_N3"  type="mix" begin="0" end="3600" from="S3_J3"  to="J3_N3" vehsPerHour="40"  departLane="best" departSpeed="max"/>
</routes>
