<?xml version="1.0" encoding="UTF-8"?>
<!-- Fixed-time program for junction C (cycle 70 s), link indices fixed below.

     linkIndex  from lane  -> to lane   dir
       0        E_in_0     -> W_out_0   straight
       1        E_in_1     -> S_out_1   left   (protected left arrow)
       2        S_in_0     -> E_out_0   right
       3        S_in_1     -> W_out_1   left
       4        W_in_0     -> S_out_0   right
       5        W_in_0     -> E_out_0   straight
       6        W_in_1     -> E_out_1   straight

     No permissive movements, no right turn on red, no U-turns. -->
<tlLogics xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/tllogic_file.xsd">
    <tlLogic id="C" type="static" programID="0" offset="0">
        <!-- main road straight (+ right from W) -->
        <phase duration="30" state="GrrrGGG" name="main_green"/>
        <phase duration="3"  state="yrrryyy" name="main_yellow"/>
        <phase duration="2"  state="rrrrrrr" name="all_red_1"/>
        <!-- protected left from E (arrow) -->
        <phase duration="10" state="rGrrrrr" name="E_left_green"/>
        <phase duration="3"  state="ryrrrrr" name="E_left_yellow"/>
        <phase duration="2"  state="rrrrrrr" name="all_red_2"/>
        <!-- minor road from S -->
        <phase duration="15" state="rrGGrrr" name="minor_green"/>
        <phase duration="3"  state="rryyrrr" name="minor_yellow"/>
        <phase duration="2"  state="rrrrrrr" name="all_red_3"/>
    </tlLogic>

    <connection from="E_in" to="W_out" fromLane="0" toLane="0" tl="C" linkIndex="0"/>
    <connection from="E_in" to="S_out" fromLane="1" toLane="1" tl="C" linkIndex="1"/>
    <connection from="S_in" to="E_out" fromLane="0" toLane="0" tl="C" linkIndex="2"/>
    <connection from="S_in" to="W_out" fromLane="1" toLane="1" tl="C" linkIndex="3"/>
    <connection from="W_in" to="S_out" fromLane="0" toLane="0" tl="C" linkIndex="4"/>
    <connection from="W_in" to="E_out" fromLane="0" toLane="0" tl="C" linkIndex="5"/>
    <connection from="W_in" to="E_out" fromLane="1" toLane="1" tl="C" linkIndex="6"/>
</tlLogics>
