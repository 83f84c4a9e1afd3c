<?xml version="1.0" encoding="UTF-8"?>
<!-- 3 lanes per direction at 50 km/h: lane 0 straight+right, lane 1 straight, lane 2 dedicated left. -->
<edges>
    <edge id="N_in" from="N" to="C" numLanes="3" speed="13.89" width="3.2" priority="2"/>
    <edge id="N_out" from="C" to="N" numLanes="3" speed="13.89" width="3.2" priority="2"/>
    <edge id="E_in" from="E" to="C" numLanes="3" speed="13.89" width="3.2" priority="2"/>
    <edge id="E_out" from="C" to="E" numLanes="3" speed="13.89" width="3.2" priority="2"/>
    <edge id="S_in" from="S" to="C" numLanes="3" speed="13.89" width="3.2" priority="2"/>
    <edge id="S_out" from="C" to="S" numLanes="3" speed="13.89" width="3.2" priority="2"/>
    <edge id="W_in" from="W" to="C" numLanes="3" speed="13.89" width="3.2" priority="2"/>
    <edge id="W_out" from="C" to="W" numLanes="3" speed="13.89" width="3.2" priority="2"/>
</edges>
