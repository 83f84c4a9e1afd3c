<?xml version="1.0" encoding="UTF-8"?>
<!-- Lane-to-lane connections at J1, J2 (no U-turns), the layout of scenes/corridor.
     Arterial: lane 0 straight + right, lane 1 straight + left.
     Cross streets (1 lane): right, straight and left from lane 0; left turns enter
     the arterial's lane 1, right turns its lane 0. -->
<connections xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/connections_file.xsd">
    <!-- ===== J1 ===== -->
    <!-- from N1 (southbound, 1 lane): right, straight, left -->
    <connection from="N1_J1" to="J1_W" fromLane="0" toLane="0"/>
    <connection from="N1_J1" to="J1_S1" fromLane="0" toLane="0"/>
    <connection from="N1_J1" to="J1_J2" fromLane="0" toLane="1"/>
    <!-- from J2 (westbound): lane 0 right + straight, lane 1 straight + left -->
    <connection from="J2_J1" to="J1_N1" fromLane="0" toLane="0"/>
    <connection from="J2_J1" to="J1_W" fromLane="0" toLane="0"/>
    <connection from="J2_J1" to="J1_W" fromLane="1" toLane="1"/>
    <connection from="J2_J1" to="J1_S1" fromLane="1" toLane="0"/>
    <!-- from S1 (northbound, 1 lane): right, straight, left -->
    <connection from="S1_J1" to="J1_J2" fromLane="0" toLane="0"/>
    <connection from="S1_J1" to="J1_N1" fromLane="0" toLane="0"/>
    <connection from="S1_J1" to="J1_W" fromLane="0" toLane="1"/>
    <!-- from W (eastbound): lane 0 right + straight, lane 1 straight + left -->
    <connection from="W_J1" to="J1_S1" fromLane="0" toLane="0"/>
    <connection from="W_J1" to="J1_J2" fromLane="0" toLane="0"/>
    <connection from="W_J1" to="J1_J2" fromLane="1" toLane="1"/>
    <connection from="W_J1" to="J1_N1" fromLane="1" toLane="0"/>
    <!-- ===== J2 ===== -->
    <!-- from N2 (southbound, 1 lane): right, straight, left -->
    <connection from="N2_J2" to="J2_J1" fromLane="0" toLane="0"/>
    <connection from="N2_J2" to="J2_S2" fromLane="0" toLane="0"/>
    <connection from="N2_J2" to="J2_E" fromLane="0" toLane="1"/>
    <!-- from E (westbound): lane 0 right + straight, lane 1 straight + left -->
    <connection from="E_J2" to="J2_N2" fromLane="0" toLane="0"/>
    <connection from="E_J2" to="J2_J1" fromLane="0" toLane="0"/>
    <connection from="E_J2" to="J2_J1" fromLane="1" toLane="1"/>
    <connection from="E_J2" to="J2_S2" fromLane="1" toLane="0"/>
    <!-- from S2 (northbound, 1 lane): right, straight, left -->
    <connection from="S2_J2" to="J2_E" fromLane="0" toLane="0"/>
    <connection from="S2_J2" to="J2_N2" fromLane="0" toLane="0"/>
    <connection from="S2_J2" to="J2_J1" fromLane="0" toLane="1"/>
    <!-- from J1 (eastbound): lane 0 right + straight, lane 1 straight + left -->
    <connection from="J1_J2" to="J2_S2" fromLane="0" toLane="0"/>
    <connection from="J1_J2" to="J2_E" fromLane="0" toLane="0"/>
    <connection from="J1_J2" to="J2_E" fromLane="1" toLane="1"/>
    <connection from="J1_J2" to="J2_N2" fromLane="1" toLane="0"/>
</connections>
