<?xml version="1.0" encoding="UTF-8"?>
<connections>
    <connection from="N_in" to="W_out" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="N_in" to="S_out" fromLane="0" toLane="0"/>  <!-- straight -->
    <connection from="N_in" to="S_out" fromLane="1" toLane="1"/>  <!-- straight -->
    <connection from="N_in" to="E_out" fromLane="2" toLane="2"/>  <!-- left -->
    <connection from="E_in" to="N_out" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="E_in" to="W_out" fromLane="0" toLane="0"/>  <!-- straight -->
    <connection from="E_in" to="W_out" fromLane="1" toLane="1"/>  <!-- straight -->
    <connection from="E_in" to="S_out" fromLane="2" toLane="2"/>  <!-- left -->
    <connection from="S_in" to="E_out" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="S_in" to="N_out" fromLane="0" toLane="0"/>  <!-- straight -->
    <connection from="S_in" to="N_out" fromLane="1" toLane="1"/>  <!-- straight -->
    <connection from="S_in" to="W_out" fromLane="2" toLane="2"/>  <!-- left -->
    <connection from="W_in" to="S_out" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="W_in" to="E_out" fromLane="0" toLane="0"/>  <!-- straight -->
    <connection from="W_in" to="E_out" fromLane="1" toLane="1"/>  <!-- straight -->
    <connection from="W_in" to="N_out" fromLane="2" toLane="2"/>  <!-- left -->
</connections>
