<?xml version="1.0" encoding="UTF-8"?>
<!-- All roads: 2 lanes per direction, 3.2 m lanes, 50 km/h (13.89 m/s). -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <!-- main road, west arm -->
    <edge id="W_in"  from="W" to="C" priority="3" numLanes="2" speed="13.89" width="3.20"/>
    <edge id="W_out" from="C" to="W" priority="3" numLanes="2" speed="13.89" width="3.20"/>
    <!-- main road, east arm -->
    <edge id="E_in"  from="E" to="C" priority="3" numLanes="2" speed="13.89" width="3.20"/>
    <edge id="E_out" from="C" to="E" priority="3" numLanes="2" speed="13.89" width="3.20"/>
    <!-- minor road, south arm -->
    <edge id="S_in"  from="S" to="C" priority="2" numLanes="2" speed="13.89" width="3.20"/>
    <edge id="S_out" from="C" to="S" priority="2" numLanes="2" speed="13.89" width="3.20"/>
</edges>
