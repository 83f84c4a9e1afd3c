<?xml version="1.0" encoding="UTF-8"?>

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="-300.00,-300.00,300.00,300.00" origBoundary="-300.00,-300.00,300.00,300.00" projParameter="!"/>

    <edge id=":C_0" function="internal">
        <lane id=":C_0_0" index="0" speed="6.51" length="9.03" width="3.20" shape="-8.00,13.60 -8.35,11.15 -9.40,9.40 -11.15,8.35 -13.60,8.00"/>
    </edge>
    <edge id=":C_1" function="internal">
        <lane id=":C_1_0" index="0" speed="13.89" length="27.20" width="3.20" shape="-8.00,13.60 -8.00,-13.60"/>
        <lane id=":C_1_1" index="1" speed="13.89" length="27.20" width="3.20" shape="-4.80,13.60 -4.80,-13.60"/>
    </edge>
    <edge id=":C_3" function="internal">
        <lane id=":C_3_0" index="0" speed="10.36" length="24.51" width="3.20" shape="-1.60,13.60 -0.65,6.95 2.20,2.20 6.95,-0.65 13.60,-1.60"/>
    </edge>
    <edge id=":C_4" function="internal">
        <lane id=":C_4_0" index="0" speed="6.51" length="9.03" width="3.20" shape="13.60,8.00 11.15,8.35 9.40,9.40 8.35,11.15 8.00,13.60"/>
    </edge>
    <edge id=":C_5" function="internal">
        <lane id=":C_5_0" index="0" speed="13.89" length="27.20" width="3.20" shape="13.60,8.00 -13.60,8.00"/>
        <lane id=":C_5_1" index="1" speed="13.89" length="27.20" width="3.20" shape="13.60,4.80 -13.60,4.80"/>
    </edge>
    <edge id=":C_7" function="internal">
        <lane id=":C_7_0" index="0" speed="10.36" length="24.51" width="3.20" shape="13.60,1.60 6.95,0.65 2.20,-2.20 -0.65,-6.95 -1.60,-13.60"/>
    </edge>
    <edge id=":C_8" function="internal">
        <lane id=":C_8_0" index="0" speed="6.51" length="9.03" width="3.20" shape="8.00,-13.60 8.35,-11.15 9.40,-9.40 11.15,-8.35 13.60,-8.00"/>
    </edge>
    <edge id=":C_9" function="internal">
        <lane id=":C_9_0" index="0" speed="13.89" length="27.20" width="3.20" shape="8.00,-13.60 8.00,13.60"/>
        <lane id=":C_9_1" index="1" speed="13.89" length="27.20" width="3.20" shape="4.80,-13.60 4.80,13.60"/>
    </edge>
    <edge id=":C_11" function="internal">
        <lane id=":C_11_0" index="0" speed="10.36" length="24.51" width="3.20" shape="1.60,-13.60 0.65,-6.95 -2.20,-2.20 -6.95,0.65 -13.60,1.60"/>
    </edge>
    <edge id=":C_12" function="internal">
        <lane id=":C_12_0" index="0" speed="6.51" length="9.03" width="3.20" shape="-13.60,-8.00 -11.15,-8.35 -9.40,-9.40 -8.35,-11.15 -8.00,-13.60"/>
    </edge>
    <edge id=":C_13" function="internal">
        <lane id=":C_13_0" index="0" speed="13.89" length="27.20" width="3.20" shape="-13.60,-8.00 13.60,-8.00"/>
        <lane id=":C_13_1" index="1" speed="13.89" length="27.20" width="3.20" shape="-13.60,-4.80 13.60,-4.80"/>
    </edge>
    <edge id=":C_15" function="internal">
        <lane id=":C_15_0" index="0" speed="10.36" length="24.51" width="3.20" shape="-13.60,-1.60 -6.95,-0.65 -2.20,2.20 0.65,6.95 1.60,13.60"/>
    </edge>

    <edge id="E_in" from="E" to="C" priority="2">
        <lane id="E_in_0" index="0" speed="13.89" length="286.40" width="3.20" shape="300.00,8.00 13.60,8.00"/>
        <lane id="E_in_1" index="1" speed="13.89" length="286.40" width="3.20" shape="300.00,4.80 13.60,4.80"/>
        <lane id="E_in_2" index="2" speed="13.89" length="286.40" width="3.20" shape="300.00,1.60 13.60,1.60"/>
    </edge>
    <edge id="E_out" from="C" to="E" priority="2">
        <lane id="E_out_0" index="0" speed="13.89" length="286.40" width="3.20" shape="13.60,-8.00 300.00,-8.00"/>
        <lane id="E_out_1" index="1" speed="13.89" length="286.40" width="3.20" shape="13.60,-4.80 300.00,-4.80"/>
        <lane id="E_out_2" index="2" speed="13.89" length="286.40" width="3.20" shape="13.60,-1.60 300.00,-1.60"/>
    </edge>
    <edge id="N_in" from="N" to="C" priority="2">
        <lane id="N_in_0" index="0" speed="13.89" length="286.40" width="3.20" shape="-8.00,300.00 -8.00,13.60"/>
        <lane id="N_in_1" index="1" speed="13.89" length="286.40" width="3.20" shape="-4.80,300.00 -4.80,13.60"/>
        <lane id="N_in_2" index="2" speed="13.89" length="286.40" width="3.20" shape="-1.60,300.00 -1.60,13.60"/>
    </edge>
    <edge id="N_out" from="C" to="N" priority="2">
        <lane id="N_out_0" index="0" speed="13.89" length="286.40" width="3.20" shape="8.00,13.60 8.00,300.00"/>
        <lane id="N_out_1" index="1" speed="13.89" length="286.40" width="3.20" shape="4.80,13.60 4.80,300.00"/>
        <lane id="N_out_2" index="2" speed="13.89" length="286.40" width="3.20" shape="1.60,13.60 1.60,300.00"/>
    </edge>
    <edge id="S_in" from="S" to="C" priority="2">
        <lane id="S_in_0" index="0" speed="13.89" length="286.40" width="3.20" shape="8.00,-300.00 8.00,-13.60"/>
        <lane id="S_in_1" index="1" speed="13.89" length="286.40" width="3.20" shape="4.80,-300.00 4.80,-13.60"/>
        <lane id="S_in_2" index="2" speed="13.89" length="286.40" width="3.20" shape="1.60,-300.00 1.60,-13.60"/>
    </edge>
    <edge id="S_out" from="C" to="S" priority="2">
        <lane id="S_out_0" index="0" speed="13.89" length="286.40" width="3.20" shape="-8.00,-13.60 -8.00,-300.00"/>
        <lane id="S_out_1" index="1" speed="13.89" length="286.40" width="3.20" shape="-4.80,-13.60 -4.80,-300.00"/>
        <lane id="S_out_2" index="2" speed="13.89" length="286.40" width="3.20" shape="-1.60,-13.60 -1.60,-300.00"/>
    </edge>
    <edge id="W_in" from="W" to="C" priority="2">
        <lane id="W_in_0" index="0" speed="13.89" length="286.40" width="3.20" shape="-300.00,-8.00 -13.60,-8.00"/>
        <lane id="W_in_1" index="1" speed="13.89" length="286.40" width="3.20" shape="-300.00,-4.80 -13.60,-4.80"/>
        <lane id="W_in_2" index="2" speed="13.89" length="286.40" width="3.20" shape="-300.00,-1.60 -13.60,-1.60"/>
    </edge>
    <edge id="W_out" from="C" to="W" priority="2">
        <lane id="W_out_0" index="0" speed="13.89" length="286.40" width="3.20" shape="-13.60,8.00 -300.00,8.00"/>
        <lane id="W_out_1" index="1" speed="13.89" length="286.40" width="3.20" shape="-13.60,4.80 -300.00,4.80"/>
        <lane id="W_out_2" index="2" speed="13.89" length="286.40" width="3.20" shape="-13.60,1.60 -300.00,1.60"/>
    </edge>

    <tlLogic id="C" type="static" programID="0" offset="0">
        <phase duration="30" state="GGGrrrrrGGGrrrrr" name="NS through + right"/>
        <phase duration="3"  state="yyyrrrrryyyrrrrr" name="NS yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrrrr" name="all red"/>
        <phase duration="10" state="rrrGrrrrrrrGrrrr" name="NS protected left"/>
        <phase duration="3"  state="rrryrrrrrrryrrrr" name="NS left yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrrrr" name="all red"/>
        <phase duration="30" state="rrrrGGGrrrrrGGGr" name="EW through + right"/>
        <phase duration="3"  state="rrrryyyrrrrryyyr" name="EW yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrrrr" name="all red"/>
        <phase duration="10" state="rrrrrrrGrrrrrrrG" name="EW protected left"/>
        <phase duration="3"  state="rrrrrrryrrrrrrry" name="EW left yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrrrr" name="all red"/>
    </tlLogic>

    <junction id="C" type="traffic_light" x="0.00" y="0.00" incLanes="N_in_0 N_in_1 N_in_2 E_in_0 E_in_1 E_in_2 S_in_0 S_in_1 S_in_2 W_in_0 W_in_1 W_in_2" intLanes=":C_0_0 :C_1_0 :C_1_1 :C_3_0 :C_4_0 :C_5_0 :C_5_1 :C_7_0 :C_8_0 :C_9_0 :C_9_1 :C_11_0 :C_12_0 :C_13_0 :C_13_1 :C_15_0" shape="-9.60,13.60 9.60,13.60 10.04,11.38 10.60,10.60 11.38,10.04 12.38,9.71 13.60,9.60 13.60,-9.60 11.38,-10.04 10.60,-10.60 10.04,-11.38 9.71,-12.38 9.60,-13.60 -9.60,-13.60 -10.04,-11.38 -10.60,-10.60 -11.38,-10.04 -12.38,-9.71 -13.60,-9.60 -13.60,9.60 -11.38,10.04 -10.60,10.60 -10.04,11.38 -9.71,12.38">
        <request index="0"  response="0000000000000000" foes="0000000001100000" cont="0"/>
        <request index="1"  response="0000000000000000" foes="1111100001100000" cont="0"/>
        <request index="2"  response="0000000000000000" foes="1111100001100000" cont="0"/>
        <request index="3"  response="0000011000000000" foes="1000011011100000" cont="0"/>
        <request index="4"  response="0000011000000000" foes="0000011000000000" cont="0"/>
        <request index="5"  response="0000011000001111" foes="1000011000001111" cont="0"/>
        <request index="6"  response="0000011000001111" foes="1000011000001111" cont="0"/>
        <request index="7"  response="0110111000001000" foes="0110111000001000" cont="0"/>
        <request index="8"  response="0000000000000000" foes="0110000000000000" cont="0"/>
        <request index="9"  response="0000000000000000" foes="0110000011111000" cont="0"/>
        <request index="10" response="0000000000000000" foes="0110000011111000" cont="0"/>
        <request index="11" response="0000000000000110" foes="1110000010000110" cont="0"/>
        <request index="12" response="0000000000000110" foes="0000000000000110" cont="0"/>
        <request index="13" response="0000111100000110" foes="0000111110000110" cont="0"/>
        <request index="14" response="0000111100000110" foes="0000111110000110" cont="0"/>
        <request index="15" response="0000100001101110" foes="0000100001101110" cont="0"/>
    </junction>
    <junction id="E" type="dead_end" x="300.00" y="0.00" incLanes="E_out_0 E_out_1 E_out_2" intLanes="" shape="300.00,0.00 300.00,-9.60 300.00,0.00"/>
    <junction id="N" type="dead_end" x="0.00" y="300.00" incLanes="N_out_0 N_out_1 N_out_2" intLanes="" shape="0.00,300.00 9.60,300.00 0.00,300.00"/>
    <junction id="S" type="dead_end" x="0.00" y="-300.00" incLanes="S_out_0 S_out_1 S_out_2" intLanes="" shape="0.00,-300.00 -9.60,-300.00 0.00,-300.00"/>
    <junction id="W" type="dead_end" x="-300.00" y="0.00" incLanes="W_out_0 W_out_1 W_out_2" intLanes="" shape="-300.00,0.00 -300.00,9.60 -300.00,0.00"/>

    <connection from="E_in" to="N_out" fromLane="0" toLane="0" via=":C_4_0" tl="C" linkIndex="4" dir="r" state="o"/>
    <connection from="E_in" to="W_out" fromLane="0" toLane="0" via=":C_5_0" tl="C" linkIndex="5" dir="s" state="o"/>
    <connection from="E_in" to="W_out" fromLane="1" toLane="1" via=":C_5_1" tl="C" linkIndex="6" dir="s" state="o"/>
    <connection from="E_in" to="S_out" fromLane="2" toLane="2" via=":C_7_0" tl="C" linkIndex="7" dir="l" state="o"/>
    <connection from="N_in" to="W_out" fromLane="0" toLane="0" via=":C_0_0" tl="C" linkIndex="0" dir="r" state="O"/>
    <connection from="N_in" to="S_out" fromLane="0" toLane="0" via=":C_1_0" tl="C" linkIndex="1" dir="s" state="O"/>
    <connection from="N_in" to="S_out" fromLane="1" toLane="1" via=":C_1_1" tl="C" linkIndex="2" dir="s" state="O"/>
    <connection from="N_in" to="E_out" fromLane="2" toLane="2" via=":C_3_0" tl="C" linkIndex="3" dir="l" state="o"/>
    <connection from="S_in" to="E_out" fromLane="0" toLane="0" via=":C_8_0" tl="C" linkIndex="8" dir="r" state="O"/>
    <connection from="S_in" to="N_out" fromLane="0" toLane="0" via=":C_9_0" tl="C" linkIndex="9" dir="s" state="O"/>
    <connection from="S_in" to="N_out" fromLane="1" toLane="1" via=":C_9_1" tl="C" linkIndex="10" dir="s" state="O"/>
    <connection from="S_in" to="W_out" fromLane="2" toLane="2" via=":C_11_0" tl="C" linkIndex="11" dir="l" state="o"/>
    <connection from="W_in" to="S_out" fromLane="0" toLane="0" via=":C_12_0" tl="C" linkIndex="12" dir="r" state="o"/>
    <connection from="W_in" to="E_out" fromLane="0" toLane="0" via=":C_13_0" tl="C" linkIndex="13" dir="s" state="o"/>
    <connection from="W_in" to="E_out" fromLane="1" toLane="1" via=":C_13_1" tl="C" linkIndex="14" dir="s" state="o"/>
    <connection from="W_in" to="N_out" fromLane="2" toLane="2" via=":C_15_0" tl="C" linkIndex="15" dir="l" state="o"/>

    <connection from=":C_0" to="W_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_1" to="S_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_1" to="S_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_3" to="E_out" fromLane="0" toLane="2" dir="l" state="M"/>
    <connection from=":C_4" to="N_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_5" to="W_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_5" to="W_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_7" to="S_out" fromLane="0" toLane="2" dir="l" state="M"/>
    <connection from=":C_8" to="E_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_9" to="N_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_9" to="N_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_11" to="W_out" fromLane="0" toLane="2" dir="l" state="M"/>
    <connection from=":C_12" to="S_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_13" to="E_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_13" to="E_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_15" to="N_out" fromLane="0" toLane="2" dir="l" state="M"/>

</net>
