<?xml version="1.0" encoding="UTF-8"?>
<!-- Fixed-time 100 s cycle. Link order per approach (N, E, S, W): lane0 right, lane0 straight, lane1 straight, lane2 left.
     Straight/right and protected-left are separate signal groups, so neighbouring lanes show different states at once. -->
<tlLogics>
    <tlLogic id="C" type="static" programID="0" offset="0">
        <phase duration="30" state="GGGrrrrrGGGrrrrr" name="NS through + right"/>
        <phase duration="3" state="yyyrrrrryyyrrrrr" name="NS yellow"/>
        <phase duration="2" state="rrrrrrrrrrrrrrrr" name="all red"/>
        <phase duration="10" state="rrrGrrrrrrrGrrrr" name="NS protected left"/>
        <phase duration="3" state="rrryrrrrrrryrrrr" name="NS left yellow"/>
        <phase duration="2" state="rrrrrrrrrrrrrrrr" name="all red"/>
        <phase duration="30" state="rrrrGGGrrrrrGGGr" name="EW through + right"/>
        <phase duration="3" state="rrrryyyrrrrryyyr" name="EW yellow"/>
        <phase duration="2" state="rrrrrrrrrrrrrrrr" name="all red"/>
        <phase duration="10" state="rrrrrrrGrrrrrrrG" name="EW protected left"/>
        <phase duration="3" state="rrrrrrryrrrrrrry" name="EW left yellow"/>
        <phase duration="2" state="rrrrrrrrrrrrrrrr" name="all red"/>
    </tlLogic>
    <connection from="N_in" to="W_out" fromLane="0" toLane="0" tl="C" linkIndex="0"/>
    <connection from="N_in" to="S_out" fromLane="0" toLane="0" tl="C" linkIndex="1"/>
    <connection from="N_in" to="S_out" fromLane="1" toLane="1" tl="C" linkIndex="2"/>
    <connection from="N_in" to="E_out" fromLane="2" toLane="2" tl="C" linkIndex="3"/>
    <connection from="E_in" to="N_out" fromLane="0" toLane="0" tl="C" linkIndex="4"/>
    <connection from="E_in" to="W_out" fromLane="0" toLane="0" tl="C" linkIndex="5"/>
    <connection from="E_in" to="W_out" fromLane="1" toLane="1" tl="C" linkIndex="6"/>
    <connection from="E_in" to="S_out" fromLane="2" toLane="2" tl="C" linkIndex="7"/>
    <connection from="S_in" to="E_out" fromLane="0" toLane="0" tl="C" linkIndex="8"/>
    <connection from="S_in" to="N_out" fromLane="0" toLane="0" tl="C" linkIndex="9"/>
    <connection from="S_in" to="N_out" fromLane="1" toLane="1" tl="C" linkIndex="10"/>
    <connection from="S_in" to="W_out" fromLane="2" toLane="2" tl="C" linkIndex="11"/>
    <connection from="W_in" to="S_out" fromLane="0" toLane="0" tl="C" linkIndex="12"/>
    <connection from="W_in" to="E_out" fromLane="0" toLane="0" tl="C" linkIndex="13"/>
    <connection from="W_in" to="E_out" fromLane="1" toLane="1" tl="C" linkIndex="14"/>
    <connection from="W_in" to="N_out" fromLane="2" toLane="2" tl="C" linkIndex="15"/>
</tlLogics>
