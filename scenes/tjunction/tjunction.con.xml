<?xml version="1.0" encoding="UTF-8"?>
<!-- Lane-to-lane connections at C (no U-turns). -->
<connections xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/connections_file.xsd">
    <!-- from W: lane 0 straight + right, lane 1 straight -->
    <connection from="W_in" to="S_out" fromLane="0" toLane="0"/>
    <connection from="W_in" to="E_out" fromLane="0" toLane="0"/>
    <connection from="W_in" to="E_out" fromLane="1" toLane="1"/>
    <!-- from E: lane 0 straight, lane 1 left (protected arrow) -->
    <connection from="E_in" to="W_out" fromLane="0" toLane="0"/>
    <connection from="E_in" to="S_out" fromLane="1" toLane="1"/>
    <!-- from S: lane 0 right, lane 1 left -->
    <connection from="S_in" to="E_out" fromLane="0" toLane="0"/>
    <connection from="S_in" to="W_out" fromLane="1" toLane="1"/>
</connections>
