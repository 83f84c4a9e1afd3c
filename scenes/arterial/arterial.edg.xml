<?xml version="1.0" encoding="UTF-8"?>
<!-- Arterial: 2 lanes per direction at 70 km/h (19.44 m/s); cross streets: 1 lane per
     direction at 50 km/h (13.89 m/s). 3.5 m lanes. Edge id = FROM_TO. -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <!-- arterial, eastbound -->
    <edge id="W_J1"  from="W"  to="J1" priority="3" numLanes="2" speed="19.44" width="3.50"/>
    <edge id="J1_J2" from="J1" to="J2" priority="3" numLanes="2" speed="19.44" width="3.50"/>
    <edge id="J2_E"  from="J2" to="E"  priority="3" numLanes="2" speed="19.44" width="3.50"/>
    <!-- arterial, westbound -->
    <edge id="E_J2"  from="E"  to="J2" priority="3" numLanes="2" speed="19.44" width="3.50"/>
    <edge id="J2_J1" from="J2" to="J1" priority="3" numLanes="2" speed="19.44" width="3.50"/>
    <edge id="J1_W"  from="J1" to="W"  priority="3" numLanes="2" speed="19.44" width="3.50"/>
    <!-- cross street at J1 -->
    <edge id="N1_J1" from="N1" to="J1" priority="1" numLanes="1" speed="13.89" width="3.50"/>
    <edge id="J1_N1" from="J1" to="N1" priority="1" numLanes="1" speed="13.89" width="3.50"/>
    <edge id="S1_J1" from="S1" to="J1" priority="1" numLanes="1" speed="13.89" width="3.50"/>
    <edge id="J1_S1" from="J1" to="S1" priority="1" numLanes="1" speed="13.89" width="3.50"/>
    <!-- cross street at J2 -->
    <edge id="N2_J2" from="N2" to="J2" priority="1" numLanes="1" speed="13.89" width="3.50"/>
    <edge id="J2_N2" from="J2" to="N2" priority="1" numLanes="1" speed="13.89" width="3.50"/>
    <edge id="S2_J2" from="S2" to="J2" priority="1" numLanes="1" speed="13.89" width="3.50"/>
    <edge id="J2_S2" from="J2" to="S2" priority="1" numLanes="1" speed="13.89" width="3.50"/>
</edges>
