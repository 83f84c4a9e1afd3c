<?xml version="1.0" encoding="UTF-8"?>

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="-560.00,-175.00,1160.00,175.00" origBoundary="-560.00,-175.00,1160.00,175.00" projParameter="!"/>

    <edge id=":J1_0" function="internal">
        <lane id=":J1_0_0" index="0" speed="6.62" length="9.27" width="3.50" shape="-1.75,11.00 -2.11,8.48 -3.19,6.69 -4.98,5.61 -7.50,5.25"/>
    </edge>
    <edge id=":J1_1" function="internal">
        <lane id=":J1_1_0" index="0" speed="13.89" length="22.00" width="3.50" shape="-1.75,11.00 -1.75,-11.00"/>
    </edge>
    <edge id=":J1_2" function="internal">
        <lane id=":J1_2_0" index="0" speed="8.93" length="6.20" width="3.50" shape="-1.75,11.00 -1.17,5.42 -0.94,4.88"/>
    </edge>
    <edge id=":J1_14" function="internal">
        <lane id=":J1_14_0" index="0" speed="8.93" length="11.63" width="3.50" shape="-0.94,4.88 0.56,1.44 3.45,-0.95 7.50,-1.75"/>
    </edge>
    <edge id=":J1_3" function="internal">
        <lane id=":J1_3_0" index="0" speed="6.62" length="9.27" width="3.50" shape="7.50,5.25 4.98,5.61 3.19,6.69 2.11,8.48 1.75,11.00"/>
    </edge>
    <edge id=":J1_4" function="internal">
        <lane id=":J1_4_0" index="0" speed="19.44" length="15.00" width="3.50" shape="7.50,5.25 -7.50,5.25"/>
        <lane id=":J1_4_1" index="1" speed="19.44" length="15.00" width="3.50" shape="7.50,1.75 -7.50,1.75"/>
    </edge>
    <edge id=":J1_6" function="internal">
        <lane id=":J1_6_0" index="0" speed="8.93" length="4.12" width="3.50" shape="7.50,1.75 3.45,0.95"/>
    </edge>
    <edge id=":J1_15" function="internal">
        <lane id=":J1_15_0" index="0" speed="8.93" length="13.70" width="3.50" shape="3.45,0.95 0.56,-1.44 -1.17,-5.42 -1.75,-11.00"/>
    </edge>
    <edge id=":J1_7" function="internal">
        <lane id=":J1_7_0" index="0" speed="6.62" length="9.27" width="3.50" shape="1.75,-11.00 2.11,-8.48 3.19,-6.69 4.98,-5.61 7.50,-5.25"/>
    </edge>
    <edge id=":J1_8" function="internal">
        <lane id=":J1_8_0" index="0" speed="13.89" length="22.00" width="3.50" shape="1.75,-11.00 1.75,11.00"/>
    </edge>
    <edge id=":J1_9" function="internal">
        <lane id=":J1_9_0" index="0" speed="8.93" length="6.20" width="3.50" shape="1.75,-11.00 1.17,-5.42 0.94,-4.88"/>
    </edge>
    <edge id=":J1_16" function="internal">
        <lane id=":J1_16_0" index="0" speed="8.93" length="11.63" width="3.50" shape="0.94,-4.88 -0.56,-1.44 -3.45,0.95 -7.50,1.75"/>
    </edge>
    <edge id=":J1_10" function="internal">
        <lane id=":J1_10_0" index="0" speed="6.62" length="9.27" width="3.50" shape="-7.50,-5.25 -4.98,-5.61 -3.19,-6.69 -2.11,-8.48 -1.75,-11.00"/>
    </edge>
    <edge id=":J1_11" function="internal">
        <lane id=":J1_11_0" index="0" speed="19.44" length="15.00" width="3.50" shape="-7.50,-5.25 7.50,-5.25"/>
        <lane id=":J1_11_1" index="1" speed="19.44" length="15.00" width="3.50" shape="-7.50,-1.75 7.50,-1.75"/>
    </edge>
    <edge id=":J1_13" function="internal">
        <lane id=":J1_13_0" index="0" speed="8.93" length="4.12" width="3.50" shape="-7.50,-1.75 -3.45,-0.95"/>
    </edge>
    <edge id=":J1_17" function="internal">
        <lane id=":J1_17_0" index="0" speed="8.93" length="13.70" width="3.50" shape="-3.45,-0.95 -0.56,1.44 1.17,5.42 1.75,11.00"/>
    </edge>
    <edge id=":J2_0" function="internal">
        <lane id=":J2_0_0" index="0" speed="6.62" length="9.27" width="3.50" shape="598.25,11.00 597.89,8.48 596.81,6.69 595.02,5.61 592.50,5.25"/>
    </edge>
    <edge id=":J2_1" function="internal">
        <lane id=":J2_1_0" index="0" speed="13.89" length="22.00" width="3.50" shape="598.25,11.00 598.25,-11.00"/>
    </edge>
    <edge id=":J2_2" function="internal">
        <lane id=":J2_2_0" index="0" speed="8.93" length="6.20" width="3.50" shape="598.25,11.00 598.83,5.42 599.06,4.88"/>
    </edge>
    <edge id=":J2_14" function="internal">
        <lane id=":J2_14_0" index="0" speed="8.93" length="11.63" width="3.50" shape="599.06,4.88 600.56,1.44 603.45,-0.95 607.50,-1.75"/>
    </edge>
    <edge id=":J2_3" function="internal">
        <lane id=":J2_3_0" index="0" speed="6.62" length="9.27" width="3.50" shape="607.50,5.25 604.98,5.61 603.19,6.69 602.11,8.48 601.75,11.00"/>
    </edge>
    <edge id=":J2_4" function="internal">
        <lane id=":J2_4_0" index="0" speed="19.44" length="15.00" width="3.50" shape="607.50,5.25 592.50,5.25"/>
        <lane id=":J2_4_1" index="1" speed="19.44" length="15.00" width="3.50" shape="607.50,1.75 592.50,1.75"/>
    </edge>
    <edge id=":J2_6" function="internal">
        <lane id=":J2_6_0" index="0" speed="8.93" length="4.12" width="3.50" shape="607.50,1.75 603.45,0.95"/>
    </edge>
    <edge id=":J2_15" function="internal">
        <lane id=":J2_15_0" index="0" speed="8.93" length="13.70" width="3.50" shape="603.45,0.95 600.56,-1.44 598.83,-5.42 598.25,-11.00"/>
    </edge>
    <edge id=":J2_7" function="internal">
        <lane id=":J2_7_0" index="0" speed="6.62" length="9.27" width="3.50" shape="601.75,-11.00 602.11,-8.48 603.19,-6.69 604.98,-5.61 607.50,-5.25"/>
    </edge>
    <edge id=":J2_8" function="internal">
        <lane id=":J2_8_0" index="0" speed="13.89" length="22.00" width="3.50" shape="601.75,-11.00 601.75,11.00"/>
    </edge>
    <edge id=":J2_9" function="internal">
        <lane id=":J2_9_0" index="0" speed="8.93" length="6.20" width="3.50" shape="601.75,-11.00 601.17,-5.42 600.94,-4.88"/>
    </edge>
    <edge id=":J2_16" function="internal">
        <lane id=":J2_16_0" index="0" speed="8.93" length="11.63" width="3.50" shape="600.94,-4.88 599.44,-1.44 596.55,0.95 592.50,1.75"/>
    </edge>
    <edge id=":J2_10" function="internal">
        <lane id=":J2_10_0" index="0" speed="6.62" length="9.27" width="3.50" shape="592.50,-5.25 595.02,-5.61 596.81,-6.69 597.89,-8.48 598.25,-11.00"/>
    </edge>
    <edge id=":J2_11" function="internal">
        <lane id=":J2_11_0" index="0" speed="19.44" length="15.00" width="3.50" shape="592.50,-5.25 607.50,-5.25"/>
        <lane id=":J2_11_1" index="1" speed="19.44" length="15.00" width="3.50" shape="592.50,-1.75 607.50,-1.75"/>
    </edge>
    <edge id=":J2_13" function="internal">
        <lane id=":J2_13_0" index="0" speed="8.93" length="4.12" width="3.50" shape="592.50,-1.75 596.55,-0.95"/>
    </edge>
    <edge id=":J2_17" function="internal">
        <lane id=":J2_17_0" index="0" speed="8.93" length="13.70" width="3.50" shape="596.55,-0.95 599.44,1.44 601.17,5.42 601.75,11.00"/>
    </edge>

    <edge id="E_J2" from="E" to="J2" priority="3">
        <lane id="E_J2_0" index="0" speed="19.44" length="552.50" width="3.50" shape="1160.00,5.25 607.50,5.25"/>
        <lane id="E_J2_1" index="1" speed="19.44" length="552.50" width="3.50" shape="1160.00,1.75 607.50,1.75"/>
    </edge>
    <edge id="J1_J2" from="J1" to="J2" priority="3">
        <lane id="J1_J2_0" index="0" speed="19.44" length="585.00" width="3.50" shape="7.50,-5.25 592.50,-5.25"/>
        <lane id="J1_J2_1" index="1" speed="19.44" length="585.00" width="3.50" shape="7.50,-1.75 592.50,-1.75"/>
    </edge>
    <edge id="J1_N1" from="J1" to="N1" priority="1">
        <lane id="J1_N1_0" index="0" speed="13.89" length="164.00" width="3.50" shape="1.75,11.00 1.75,175.00"/>
    </edge>
    <edge id="J1_S1" from="J1" to="S1" priority="1">
        <lane id="J1_S1_0" index="0" speed="13.89" length="164.00" width="3.50" shape="-1.75,-11.00 -1.75,-175.00"/>
    </edge>
    <edge id="J1_W" from="J1" to="W" priority="3">
        <lane id="J1_W_0" index="0" speed="19.44" length="552.50" width="3.50" shape="-7.50,5.25 -560.00,5.25"/>
        <lane id="J1_W_1" index="1" speed="19.44" length="552.50" width="3.50" shape="-7.50,1.75 -560.00,1.75"/>
    </edge>
    <edge id="J2_E" from="J2" to="E" priority="3">
        <lane id="J2_E_0" index="0" speed="19.44" length="552.50" width="3.50" shape="607.50,-5.25 1160.00,-5.25"/>
        <lane id="J2_E_1" index="1" speed="19.44" length="552.50" width="3.50" shape="607.50,-1.75 1160.00,-1.75"/>
    </edge>
    <edge id="J2_J1" from="J2" to="J1" priority="3">
        <lane id="J2_J1_0" index="0" speed="19.44" length="585.00" width="3.50" shape="592.50,5.25 7.50,5.25"/>
        <lane id="J2_J1_1" index="1" speed="19.44" length="585.00" width="3.50" shape="592.50,1.75 7.50,1.75"/>
    </edge>
    <edge id="J2_N2" from="J2" to="N2" priority="1">
        <lane id="J2_N2_0" index="0" speed="13.89" length="164.00" width="3.50" shape="601.75,11.00 601.75,175.00"/>
    </edge>
    <edge id="J2_S2" from="J2" to="S2" priority="1">
        <lane id="J2_S2_0" index="0" speed="13.89" length="164.00" width="3.50" shape="598.25,-11.00 598.25,-175.00"/>
    </edge>
    <edge id="N1_J1" from="N1" to="J1" priority="1">
        <lane id="N1_J1_0" index="0" speed="13.89" length="164.00" width="3.50" shape="-1.75,175.00 -1.75,11.00"/>
    </edge>
    <edge id="N2_J2" from="N2" to="J2" priority="1">
        <lane id="N2_J2_0" index="0" speed="13.89" length="164.00" width="3.50" shape="598.25,175.00 598.25,11.00"/>
    </edge>
    <edge id="S1_J1" from="S1" to="J1" priority="1">
        <lane id="S1_J1_0" index="0" speed="13.89" length="164.00" width="3.50" shape="1.75,-175.00 1.75,-11.00"/>
    </edge>
    <edge id="S2_J2" from="S2" to="J2" priority="1">
        <lane id="S2_J2_0" index="0" speed="13.89" length="164.00" width="3.50" shape="601.75,-175.00 601.75,-11.00"/>
    </edge>
    <edge id="W_J1" from="W" to="J1" priority="3">
        <lane id="W_J1_0" index="0" speed="19.44" length="552.50" width="3.50" shape="-560.00,-5.25 -7.50,-5.25"/>
        <lane id="W_J1_1" index="1" speed="19.44" length="552.50" width="3.50" shape="-560.00,-1.75 -7.50,-1.75"/>
    </edge>

    <tlLogic id="J1" type="static" programID="0" offset="0">
        <phase duration="55" state="rrrGGGgrrrGGGg" name="arterial_green"/>
        <phase duration="4"  state="rrryyyyrrryyyy" name="arterial_yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrr" name="all_red_1"/>
        <phase duration="24" state="GGgrrrrGGgrrrr" name="cross_green"/>
        <phase duration="3"  state="yyyrrrryyyrrrr" name="cross_yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrr" name="all_red_2"/>
    </tlLogic>
    <tlLogic id="J2" type="static" programID="0" offset="31">
        <phase duration="55" state="rrrGGGgrrrGGGg" name="arterial_green"/>
        <phase duration="4"  state="rrryyyyrrryyyy" name="arterial_yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrr" name="all_red_1"/>
        <phase duration="24" state="GGgrrrrGGgrrrr" name="cross_green"/>
        <phase duration="3"  state="yyyrrrryyyrrrr" name="cross_yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrr" name="all_red_2"/>
    </tlLogic>

    <junction id="E" type="dead_end" x="1160.00" y="0.00" incLanes="J2_E_0 J2_E_1" intLanes="" shape="1160.00,0.00 1160.00,-7.00 1160.00,0.00"/>
    <junction id="J1" type="traffic_light" x="0.00" y="0.00" incLanes="N1_J1_0 J2_J1_0 J2_J1_1 S1_J1_0 W_J1_0 W_J1_1" intLanes=":J1_0_0 :J1_1_0 :J1_14_0 :J1_3_0 :J1_4_0 :J1_4_1 :J1_15_0 :J1_7_0 :J1_8_0 :J1_16_0 :J1_10_0 :J1_11_0 :J1_11_1 :J1_17_0" shape="-3.50,11.00 3.50,11.00 3.94,8.78 4.50,8.00 5.28,7.44 6.28,7.11 7.50,7.00 7.50,-7.00 5.28,-7.44 4.50,-8.00 3.94,-8.78 3.61,-9.78 3.50,-11.00 -3.50,-11.00 -3.94,-8.78 -4.50,-8.00 -5.28,-7.44 -6.28,-7.11 -7.50,-7.00 -7.50,7.00 -5.28,7.44 -4.50,8.00 -3.94,8.78 -3.61,9.78">
        <request index="0"  response="00000000110000" foes="00000000110000" cont="0"/>
        <request index="1"  response="11110001110000" foes="11111001110000" cont="0"/>
        <request index="2"  response="11100101110000" foes="11100101110000" cont="1"/>
        <request index="3"  response="00000000000000" foes="10000100000000" cont="0"/>
        <request index="4"  response="00000000000100" foes="10001100000111" cont="0"/>
        <request index="5"  response="00001000000100" foes="10001100000111" cont="0"/>
        <request index="6"  response="01111000000100" foes="01111100000110" cont="1"/>
        <request index="7"  response="01100000000000" foes="01100000000000" cont="0"/>
        <request index="8"  response="11100001111000" foes="11100001111100" cont="0"/>
        <request index="9"  response="11100001110010" foes="11100001110010" cont="1"/>
        <request index="10" response="00000000000000" foes="00000001000010" cont="0"/>
        <request index="11" response="00001000000000" foes="00001111000110" cont="0"/>
        <request index="12" response="00001000000100" foes="00001111000110" cont="0"/>
        <request index="13" response="00001000111100" foes="00001100111110" cont="1"/>
    </junction>
    <junction id="J2" type="traffic_light" x="600.00" y="0.00" incLanes="N2_J2_0 E_J2_0 E_J2_1 S2_J2_0 J1_J2_0 J1_J2_1" intLanes=":J2_0_0 :J2_1_0 :J2_14_0 :J2_3_0 :J2_4_0 :J2_4_1 :J2_15_0 :J2_7_0 :J2_8_0 :J2_16_0 :J2_10_0 :J2_11_0 :J2_11_1 :J2_17_0" shape="596.50,11.00 603.50,11.00 603.94,8.78 604.50,8.00 605.28,7.44 606.28,7.11 607.50,7.00 607.50,-7.00 605.28,-7.44 604.50,-8.00 603.94,-8.78 603.61,-9.78 603.50,-11.00 596.50,-11.00 596.06,-8.78 595.50,-8.00 594.72,-7.44 593.72,-7.11 592.50,-7.00 592.50,7.00 594.72,7.44 595.50,8.00 596.06,8.78 596.39,9.78">
        <request index="0"  response="00000000110000" foes="00000000110000" cont="0"/>
        <request index="1"  response="11110001110000" foes="11111001110000" cont="0"/>
        <request index="2"  response="11100101110000" foes="11100101110000" cont="1"/>
        <request index="3"  response="00000000000000" foes="10000100000000" cont="0"/>
        <request index="4"  response="00000000000100" foes="10001100000111" cont="0"/>
        <request index="5"  response="00001000000100" foes="10001100000111" cont="0"/>
        <request index="6"  response="01111000000100" foes="01111100000110" cont="1"/>
        <request index="7"  response="01100000000000" foes="01100000000000" cont="0"/>
        <request index="8"  response="11100001111000" foes="11100001111100" cont="0"/>
        <request index="9"  response="11100001110010" foes="11100001110010" cont="1"/>
        <request index="10" response="00000000000000" foes="00000001000010" cont="0"/>
        <request index="11" response="00001000000000" foes="00001111000110" cont="0"/>
        <request index="12" response="00001000000100" foes="00001111000110" cont="0"/>
        <request index="13" response="00001000111100" foes="00001100111110" cont="1"/>
    </junction>
    <junction id="N1" type="dead_end" x="0.00" y="175.00" incLanes="J1_N1_0" intLanes="" shape="0.00,175.00 3.50,175.00 0.00,175.00"/>
    <junction id="N2" type="dead_end" x="600.00" y="175.00" incLanes="J2_N2_0" intLanes="" shape="600.00,175.00 603.50,175.00 600.00,175.00"/>
    <junction id="S1" type="dead_end" x="0.00" y="-175.00" incLanes="J1_S1_0" intLanes="" shape="0.00,-175.00 -3.50,-175.00 0.00,-175.00"/>
    <junction id="S2" type="dead_end" x="600.00" y="-175.00" incLanes="J2_S2_0" intLanes="" shape="600.00,-175.00 596.50,-175.00 600.00,-175.00"/>
    <junction id="W" type="dead_end" x="-560.00" y="0.00" incLanes="J1_W_0 J1_W_1" intLanes="" shape="-560.00,0.00 -560.00,7.00 -560.00,0.00"/>

    <junction id=":J1_14_0" type="internal" x="-0.94" y="4.88" incLanes=":J1_2_0 S1_J1_0" intLanes=":J1_4_0 :J1_4_1 :J1_6_0 :J1_7_0 :J1_8_0 :J1_11_0 :J1_11_1 :J1_13_0"/>
    <junction id=":J1_15_0" type="internal" x="3.45" y="0.95" incLanes=":J1_6_0 W_J1_0 W_J1_1" intLanes=":J1_1_0 :J1_2_0 :J1_8_0 :J1_9_0 :J1_10_0 :J1_11_0 :J1_11_1"/>
    <junction id=":J1_16_0" type="internal" x="0.94" y="-4.88" incLanes=":J1_9_0 N1_J1_0" intLanes=":J1_0_0 :J1_1_0 :J1_4_0 :J1_4_1 :J1_6_0 :J1_11_0 :J1_11_1 :J1_13_0"/>
    <junction id=":J1_17_0" type="internal" x="-3.45" y="-0.95" incLanes=":J1_13_0 J2_J1_0 J2_J1_1" intLanes=":J1_1_0 :J1_2_0 :J1_3_0 :J1_4_0 :J1_4_1 :J1_8_0 :J1_9_0"/>
    <junction id=":J2_14_0" type="internal" x="599.06" y="4.88" incLanes=":J2_2_0 S2_J2_0" intLanes=":J2_4_0 :J2_4_1 :J2_6_0 :J2_7_0 :J2_8_0 :J2_11_0 :J2_11_1 :J2_13_0"/>
    <junction id=":J2_15_0" type="internal" x="603.45" y="0.95" incLanes=":J2_6_0 J1_J2_0 J1_J2_1" intLanes=":J2_1_0 :J2_2_0 :J2_8_0 :J2_9_0 :J2_10_0 :J2_11_0 :J2_11_1"/>
    <junction id=":J2_16_0" type="internal" x="600.94" y="-4.88" incLanes=":J2_9_0 N2_J2_0" intLanes=":J2_0_0 :J2_1_0 :J2_4_0 :J2_4_1 :J2_6_0 :J2_11_0 :J2_11_1 :J2_13_0"/>
    <junction id=":J2_17_0" type="internal" x="596.55" y="-0.95" incLanes=":J2_13_0 E_J2_0 E_J2_1" intLanes=":J2_1_0 :J2_2_0 :J2_3_0 :J2_4_0 :J2_4_1 :J2_8_0 :J2_9_0"/>

    <connection from="E_J2" to="J2_N2" fromLane="0" toLane="0" via=":J2_3_0" tl="J2" linkIndex="3" dir="r" state="O"/>
    <connection from="E_J2" to="J2_J1" fromLane="0" toLane="0" via=":J2_4_0" tl="J2" linkIndex="4" dir="s" state="O"/>
    <connection from="E_J2" to="J2_J1" fromLane="1" toLane="1" via=":J2_4_1" tl="J2" linkIndex="5" dir="s" state="O"/>
    <connection from="E_J2" to="J2_S2" fromLane="1" toLane="0" via=":J2_6_0" tl="J2" linkIndex="6" dir="l" state="o"/>
    <connection from="J1_J2" to="J2_S2" fromLane="0" toLane="0" via=":J2_10_0" tl="J2" linkIndex="10" dir="r" state="O"/>
    <connection from="J1_J2" to="J2_E" fromLane="0" toLane="0" via=":J2_11_0" tl="J2" linkIndex="11" dir="s" state="O"/>
    <connection from="J1_J2" to="J2_E" fromLane="1" toLane="1" via=":J2_11_1" tl="J2" linkIndex="12" dir="s" state="O"/>
    <connection from="J1_J2" to="J2_N2" fromLane="1" toLane="0" via=":J2_13_0" tl="J2" linkIndex="13" dir="l" state="o"/>
    <connection from="J2_J1" to="J1_N1" fromLane="0" toLane="0" via=":J1_3_0" tl="J1" linkIndex="3" dir="r" state="O"/>
    <connection from="J2_J1" to="J1_W" fromLane="0" toLane="0" via=":J1_4_0" tl="J1" linkIndex="4" dir="s" state="O"/>
    <connection from="J2_J1" to="J1_W" fromLane="1" toLane="1" via=":J1_4_1" tl="J1" linkIndex="5" dir="s" state="O"/>
    <connection from="J2_J1" to="J1_S1" fromLane="1" toLane="0" via=":J1_6_0" tl="J1" linkIndex="6" dir="l" state="o"/>
    <connection from="N1_J1" to="J1_W" fromLane="0" toLane="0" via=":J1_0_0" tl="J1" linkIndex="0" dir="r" state="o"/>
    <connection from="N1_J1" to="J1_S1" fromLane="0" toLane="0" via=":J1_1_0" tl="J1" linkIndex="1" dir="s" state="o"/>
    <connection from="N1_J1" to="J1_J2" fromLane="0" toLane="1" via=":J1_2_0" tl="J1" linkIndex="2" dir="l" state="o"/>
    <connection from="N2_J2" to="J2_J1" fromLane="0" toLane="0" via=":J2_0_0" tl="J2" linkIndex="0" dir="r" state="o"/>
    <connection from="N2_J2" to="J2_S2" fromLane="0" toLane="0" via=":J2_1_0" tl="J2" linkIndex="1" dir="s" state="o"/>
    <connection from="N2_J2" to="J2_E" fromLane="0" toLane="1" via=":J2_2_0" tl="J2" linkIndex="2" dir="l" state="o"/>
    <connection from="S1_J1" to="J1_J2" fromLane="0" toLane="0" via=":J1_7_0" tl="J1" linkIndex="7" dir="r" state="o"/>
    <connection from="S1_J1" to="J1_N1" fromLane="0" toLane="0" via=":J1_8_0" tl="J1" linkIndex="8" dir="s" state="o"/>
    <connection from="S1_J1" to="J1_W" fromLane="0" toLane="1" via=":J1_9_0" tl="J1" linkIndex="9" dir="l" state="o"/>
    <connection from="S2_J2" to="J2_E" fromLane="0" toLane="0" via=":J2_7_0" tl="J2" linkIndex="7" dir="r" state="o"/>
    <connection from="S2_J2" to="J2_N2" fromLane="0" toLane="0" via=":J2_8_0" tl="J2" linkIndex="8" dir="s" state="o"/>
    <connection from="S2_J2" to="J2_J1" fromLane="0" toLane="1" via=":J2_9_0" tl="J2" linkIndex="9" dir="l" state="o"/>
    <connection from="W_J1" to="J1_S1" fromLane="0" toLane="0" via=":J1_10_0" tl="J1" linkIndex="10" dir="r" state="O"/>
    <connection from="W_J1" to="J1_J2" fromLane="0" toLane="0" via=":J1_11_0" tl="J1" linkIndex="11" dir="s" state="O"/>
    <connection from="W_J1" to="J1_J2" fromLane="1" toLane="1" via=":J1_11_1" tl="J1" linkIndex="12" dir="s" state="O"/>
    <connection from="W_J1" to="J1_N1" fromLane="1" toLane="0" via=":J1_13_0" tl="J1" linkIndex="13" dir="l" state="o"/>

    <connection from=":J1_0" to="J1_W" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J1_1" to="J1_S1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J1_2" to="J1_J2" fromLane="0" toLane="1" via=":J1_14_0" dir="l" state="m"/>
    <connection from=":J1_14" to="J1_J2" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":J1_3" to="J1_N1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J1_4" to="J1_W" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J1_4" to="J1_W" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":J1_6" to="J1_S1" fromLane="0" toLane="0" via=":J1_15_0" dir="l" state="m"/>
    <connection from=":J1_15" to="J1_S1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J1_7" to="J1_J2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J1_8" to="J1_N1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J1_9" to="J1_W" fromLane="0" toLane="1" via=":J1_16_0" dir="l" state="m"/>
    <connection from=":J1_16" to="J1_W" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":J1_10" to="J1_S1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J1_11" to="J1_J2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J1_11" to="J1_J2" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":J1_13" to="J1_N1" fromLane="0" toLane="0" via=":J1_17_0" dir="l" state="m"/>
    <connection from=":J1_17" to="J1_N1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J2_0" to="J2_J1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J2_1" to="J2_S2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J2_2" to="J2_E" fromLane="0" toLane="1" via=":J2_14_0" dir="l" state="m"/>
    <connection from=":J2_14" to="J2_E" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":J2_3" to="J2_N2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J2_4" to="J2_J1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J2_4" to="J2_J1" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":J2_6" to="J2_S2" fromLane="0" toLane="0" via=":J2_15_0" dir="l" state="m"/>
    <connection from=":J2_15" to="J2_S2" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J2_7" to="J2_E" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J2_8" to="J2_N2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J2_9" to="J2_J1" fromLane="0" toLane="1" via=":J2_16_0" dir="l" state="m"/>
    <connection from=":J2_16" to="J2_J1" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":J2_10" to="J2_S2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J2_11" to="J2_E" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J2_11" to="J2_E" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":J2_13" to="J2_N2" fromLane="0" toLane="0" via=":J2_17_0" dir="l" state="m"/>
    <connection from=":J2_17" to="J2_N2" fromLane="0" toLane="0" dir="l" state="M"/>

</net>
