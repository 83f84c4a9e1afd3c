<?xml version="1.0" encoding="UTF-8"?>

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="-300.00,-300.00,300.00,0.00" origBoundary="-300.00,-300.00,300.00,0.00" projParameter="!"/>

    <edge id=":C_0" function="internal">
        <lane id=":C_0_0" index="0" speed="13.89" length="20.80" width="3.20" shape="10.40,4.80 -10.40,4.80"/>
    </edge>
    <edge id=":C_1" function="internal">
        <lane id=":C_1_0" index="0" speed="9.26" length="19.35" width="3.20" shape="10.40,1.60 5.15,0.85 1.40,-1.40 -0.85,-5.15 -1.60,-10.40"/>
    </edge>
    <edge id=":C_2" function="internal">
        <lane id=":C_2_0" index="0" speed="6.51" length="9.03" width="3.20" shape="4.80,-10.40 5.15,-7.95 6.20,-6.20 7.95,-5.15 10.40,-4.80"/>
    </edge>
    <edge id=":C_3" function="internal">
        <lane id=":C_3_0" index="0" speed="9.26" length="19.35" width="3.20" shape="1.60,-10.40 0.85,-5.15 -1.40,-1.40 -5.15,0.85 -10.40,1.60"/>
    </edge>
    <edge id=":C_4" function="internal">
        <lane id=":C_4_0" index="0" speed="6.51" length="9.03" width="3.20" shape="-10.40,-4.80 -7.95,-5.15 -6.20,-6.20 -5.15,-7.95 -4.80,-10.40"/>
    </edge>
    <edge id=":C_5" function="internal">
        <lane id=":C_5_0" index="0" speed="13.89" length="20.80" width="3.20" shape="-10.40,-4.80 10.40,-4.80"/>
        <lane id=":C_5_1" index="1" speed="13.89" length="20.80" width="3.20" shape="-10.40,-1.60 10.40,-1.60"/>
    </edge>

    <edge id="E_in" from="E" to="C" priority="3">
        <lane id="E_in_0" index="0" speed="13.89" length="289.60" width="3.20" shape="300.00,4.80 10.40,4.80"/>
        <lane id="E_in_1" index="1" speed="13.89" length="289.60" width="3.20" shape="300.00,1.60 10.40,1.60"/>
    </edge>
    <edge id="E_out" from="C" to="E" priority="3">
        <lane id="E_out_0" index="0" speed="13.89" length="289.60" width="3.20" shape="10.40,-4.80 300.00,-4.80"/>
        <lane id="E_out_1" index="1" speed="13.89" length="289.60" width="3.20" shape="10.40,-1.60 300.00,-1.60"/>
    </edge>
    <edge id="S_in" from="S" to="C" priority="2">
        <lane id="S_in_0" index="0" speed="13.89" length="289.60" width="3.20" shape="4.80,-300.00 4.80,-10.40"/>
        <lane id="S_in_1" index="1" speed="13.89" length="289.60" width="3.20" shape="1.60,-300.00 1.60,-10.40"/>
    </edge>
    <edge id="S_out" from="C" to="S" priority="2">
        <lane id="S_out_0" index="0" speed="13.89" length="289.60" width="3.20" shape="-4.80,-10.40 -4.80,-300.00"/>
        <lane id="S_out_1" index="1" speed="13.89" length="289.60" width="3.20" shape="-1.60,-10.40 -1.60,-300.00"/>
    </edge>
    <edge id="W_in" from="W" to="C" priority="3">
        <lane id="W_in_0" index="0" speed="13.89" length="289.60" width="3.20" shape="-300.00,-4.80 -10.40,-4.80"/>
        <lane id="W_in_1" index="1" speed="13.89" length="289.60" width="3.20" shape="-300.00,-1.60 -10.40,-1.60"/>
    </edge>
    <edge id="W_out" from="C" to="W" priority="3">
        <lane id="W_out_0" index="0" speed="13.89" length="289.60" width="3.20" shape="-10.40,4.80 -300.00,4.80"/>
        <lane id="W_out_1" index="1" speed="13.89" length="289.60" width="3.20" shape="-10.40,1.60 -300.00,1.60"/>
    </edge>

    <tlLogic id="C" type="static" programID="0" offset="0">
        <phase duration="30" state="GrrrGGG" name="main_green"/>
        <phase duration="3"  state="yrrryyy" name="main_yellow"/>
        <phase duration="2"  state="rrrrrrr" name="all_red_1"/>
        <phase duration="10" state="rGrrrrr" name="E_left_green"/>
        <phase duration="3"  state="ryrrrrr" name="E_left_yellow"/>
        <phase duration="2"  state="rrrrrrr" name="all_red_2"/>
        <phase duration="15" state="rrGGrrr" name="minor_green"/>
        <phase duration="3"  state="rryyrrr" name="minor_yellow"/>
        <phase duration="2"  state="rrrrrrr" name="all_red_3"/>
    </tlLogic>

    <junction id="C" type="traffic_light" x="0.00" y="0.00" incLanes="E_in_0 E_in_1 S_in_0 S_in_1 W_in_0 W_in_1" intLanes=":C_0_0 :C_1_0 :C_2_0 :C_3_0 :C_4_0 :C_5_0 :C_5_1" shape="10.40,6.40 10.40,-6.40 8.18,-6.84 7.40,-7.40 6.84,-8.18 6.51,-9.18 6.40,-10.40 -6.40,-10.40 -6.84,-8.18 -7.40,-7.40 -8.18,-6.84 -9.18,-6.51 -10.40,-6.40 -10.40,6.40">
        <request index="0" response="0000000" foes="0000000" cont="0"/>
        <request index="1" response="1100000" foes="1101000" cont="0"/>
        <request index="2" response="1100000" foes="1100000" cont="0"/>
        <request index="3" response="1100010" foes="1100010" cont="0"/>
        <request index="4" response="0000000" foes="0000000" cont="0"/>
        <request index="5" response="0000000" foes="0001110" cont="0"/>
        <request index="6" response="0000000" foes="0001110" cont="0"/>
    </junction>
    <junction id="E" type="dead_end" x="300.00" y="0.00" incLanes="E_out_0 E_out_1" intLanes="" shape="300.00,0.00 300.00,-6.40 300.00,0.00"/>
    <junction id="S" type="dead_end" x="0.00" y="-300.00" incLanes="S_out_0 S_out_1" intLanes="" shape="0.00,-300.00 -6.40,-300.00 0.00,-300.00"/>
    <junction id="W" type="dead_end" x="-300.00" y="0.00" incLanes="W_out_0 W_out_1" intLanes="" shape="-300.00,0.00 -300.00,6.40 -300.00,0.00"/>

    <connection from="E_in" to="W_out" fromLane="0" toLane="0" via=":C_0_0" tl="C" linkIndex="0" dir="s" state="O"/>
    <connection from="E_in" to="S_out" fromLane="1" toLane="1" via=":C_1_0" tl="C" linkIndex="1" dir="l" state="o"/>
    <connection from="S_in" to="E_out" fromLane="0" toLane="0" via=":C_2_0" tl="C" linkIndex="2" dir="r" state="o"/>
    <connection from="S_in" to="W_out" fromLane="1" toLane="1" via=":C_3_0" tl="C" linkIndex="3" dir="l" state="o"/>
    <connection from="W_in" to="S_out" fromLane="0" toLane="0" via=":C_4_0" tl="C" linkIndex="4" dir="r" state="O"/>
    <connection from="W_in" to="E_out" fromLane="0" toLane="0" via=":C_5_0" tl="C" linkIndex="5" dir="s" state="O"/>
    <connection from="W_in" to="E_out" fromLane="1" toLane="1" via=":C_5_1" tl="C" linkIndex="6" dir="s" state="O"/>

    <connection from=":C_0" to="W_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_1" to="S_out" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":C_2" to="E_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_3" to="W_out" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":C_4" to="S_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_5" to="E_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_5" to="E_out" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
