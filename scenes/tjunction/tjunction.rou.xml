<?xml version="1.0" encoding="UTF-8"?>
<!-- Background demand for the T-junction, one hour (0..3600 s).
     Main approaches: W 430 veh/h, E 430 veh/h; minor approach S 140 veh/h. -->
<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">
    <vType id="car" vClass="passenger" length="4.5" width="1.8" height="1.5" color="0.7,0.7,0.75"/>
    <vType id="van" vClass="delivery" length="5.5" width="2.0" height="2.4" color="0.9,0.9,0.9"/>
    <vType id="truck" vClass="truck" length="12.0" width="2.5" height="3.8" accel="1.2" decel="4.0" maxSpeed="25"/>
    <vType id="bus" vClass="bus" length="12.0" width="2.55" height="3.2" accel="1.2" decel="4.0"/>
    <vTypeDistribution id="mix" vTypes="car van truck bus" probabilities="0.72 0.12 0.10 0.06"/>

    <!-- from W -->
    <flow id="W_E" type="mix" begin="0" end="3600" from="W_in" to="E_out" vehsPerHour="350" departLane="best" departSpeed="max"/>
    <flow id="W_S" type="mix" begin="0" end="3600" from="W_in" to="S_out" vehsPerHour="80"  departLane="best" departSpeed="max"/>
    <!-- from E -->
    <flow id="E_W" type="mix" begin="0" end="3600" from="E_in" to="W_out" vehsPerHour="330" departLane="best" departSpeed="max"/>
    <flow id="E_S" type="mix" begin="0" end="3600" from="E_in" to="S_out" vehsPerHour="100" departLane="best" departSpeed="max"/>
    <!-- from S -->
    <flow id="S_E" type="mix" begin="0" end="3600" from="S_in" to="E_out" vehsPerHour="70"  departLane="best" departSpeed="max"/>
    <flow id="S_W" type="mix" begin="0" end="3600" from="S_in" to="W_out" vehsPerHour="70"  departLane="best" departSpeed="max"/>
</routes>
