<?xml version="1.0" encoding="UTF-8"?>

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="-300.00,-150.00,800.00,150.00" origBoundary="-300.00,-150.00,800.00,150.00" projParameter="!"/>

    <edge id=":J1_0" function="internal">
        <lane id=":J1_0_0" index="0" speed="6.51" length="9.03" width="3.20" shape="-1.60,10.40 -1.95,7.95 -3.00,6.20 -4.75,5.15 -7.20,4.80"/>
    </edge>
    <edge id=":J1_1" function="internal">
        <lane id=":J1_1_0" index="0" speed="13.89" length="20.80" width="3.20" shape="-1.60,10.40 -1.60,-10.40"/>
    </edge>
    <edge id=":J1_2" function="internal">
        <lane id=":J1_2_0" index="0" speed="8.67" length="5.56" width="3.20" shape="-1.60,10.40 -1.05,5.15 -0.94,4.89"/>
    </edge>
    <edge id=":J1_14" function="internal">
        <lane id=":J1_14_0" index="0" speed="8.67" length="11.29" width="3.20" shape="-0.94,4.89 0.60,1.40 3.35,-0.85 7.20,-1.60"/>
    </edge>
    <edge id=":J1_3" function="internal">
        <lane id=":J1_3_0" index="0" speed="6.51" length="9.03" width="3.20" shape="7.20,4.80 4.75,5.15 3.00,6.20 1.95,7.95 1.60,10.40"/>
    </edge>
    <edge id=":J1_4" function="internal">
        <lane id=":J1_4_0" index="0" speed="13.89" length="14.40" width="3.20" shape="7.20,4.80 -7.20,4.80"/>
        <lane id=":J1_4_1" index="1" speed="13.89" length="14.40" width="3.20" shape="7.20,1.60 -7.20,1.60"/>
    </edge>
    <edge id=":J1_6" function="internal">
        <lane id=":J1_6_0" index="0" speed="8.67" length="3.71" width="3.20" shape="7.20,1.60 3.56,0.89"/>
    </edge>
    <edge id=":J1_15" function="internal">
        <lane id=":J1_15_0" index="0" speed="8.67" length="13.14" width="3.20" shape="3.56,0.89 3.35,0.85 0.60,-1.40 -1.05,-5.15 -1.60,-10.40"/>
    </edge>
    <edge id=":J1_7" function="internal">
        <lane id=":J1_7_0" index="0" speed="6.51" length="9.03" width="3.20" shape="1.60,-10.40 1.95,-7.95 3.00,-6.20 4.75,-5.15 7.20,-4.80"/>
    </edge>
    <edge id=":J1_8" function="internal">
        <lane id=":J1_8_0" index="0" speed="13.89" length="20.80" width="3.20" shape="1.60,-10.40 1.60,10.40"/>
    </edge>
    <edge id=":J1_9" function="internal">
        <lane id=":J1_9_0" index="0" speed="8.67" length="5.56" width="3.20" shape="1.60,-10.40 1.05,-5.15 0.94,-4.89"/>
    </edge>
    <edge id=":J1_16" function="internal">
        <lane id=":J1_16_0" index="0" speed="8.67" length="11.29" width="3.20" shape="0.94,-4.89 -0.60,-1.40 -3.35,0.85 -7.20,1.60"/>
    </edge>
    <edge id=":J1_10" function="internal">
        <lane id=":J1_10_0" index="0" speed="6.51" length="9.03" width="3.20" shape="-7.20,-4.80 -4.75,-5.15 -3.00,-6.20 -1.95,-7.95 -1.60,-10.40"/>
    </edge>
    <edge id=":J1_11" function="internal">
        <lane id=":J1_11_0" index="0" speed="13.89" length="14.40" width="3.20" shape="-7.20,-4.80 7.20,-4.80"/>
        <lane id=":J1_11_1" index="1" speed="13.89" length="14.40" width="3.20" shape="-7.20,-1.60 7.20,-1.60"/>
    </edge>
    <edge id=":J1_13" function="internal">
        <lane id=":J1_13_0" index="0" speed="8.67" length="3.71" width="3.20" shape="-7.20,-1.60 -3.56,-0.89"/>
    </edge>
    <edge id=":J1_17" function="internal">
        <lane id=":J1_17_0" index="0" speed="8.67" length="13.14" width="3.20" shape="-3.56,-0.89 -3.35,-0.85 -0.60,1.40 1.05,5.15 1.60,10.40"/>
    </edge>
    <edge id=":J2_0" function="internal">
        <lane id=":J2_0_0" index="0" speed="6.51" length="9.03" width="3.20" shape="248.40,10.40 248.05,7.95 247.00,6.20 245.25,5.15 242.80,4.80"/>
    </edge>
    <edge id=":J2_1" function="internal">
        <lane id=":J2_1_0" index="0" speed="13.89" length="20.80" width="3.20" shape="248.40,10.40 248.40,-10.40"/>
    </edge>
    <edge id=":J2_2" function="internal">
        <lane id=":J2_2_0" index="0" speed="8.67" length="5.56" width="3.20" shape="248.40,10.40 248.95,5.15 249.06,4.89"/>
    </edge>
    <edge id=":J2_14" function="internal">
        <lane id=":J2_14_0" index="0" speed="8.67" length="11.29" width="3.20" shape="249.06,4.89 250.60,1.40 253.35,-0.85 257.20,-1.60"/>
    </edge>
    <edge id=":J2_3" function="internal">
        <lane id=":J2_3_0" index="0" speed="6.51" length="9.03" width="3.20" shape="257.20,4.80 254.75,5.15 253.00,6.20 251.95,7.95 251.60,10.40"/>
    </edge>
    <edge id=":J2_4" function="internal">
        <lane id=":J2_4_0" index="0" speed="13.89" length="14.40" width="3.20" shape="257.20,4.80 242.80,4.80"/>
        <lane id=":J2_4_1" index="1" speed="13.89" length="14.40" width="3.20" shape="257.20,1.60 242.80,1.60"/>
    </edge>
    <edge id=":J2_6" function="internal">
        <lane id=":J2_6_0" index="0" speed="8.67" length="3.71" width="3.20" shape="257.20,1.60 253.56,0.89"/>
    </edge>
    <edge id=":J2_15" function="internal">
        <lane id=":J2_15_0" index="0" speed="8.67" length="13.14" width="3.20" shape="253.56,0.89 253.35,0.85 250.60,-1.40 248.95,-5.15 248.40,-10.40"/>
    </edge>
    <edge id=":J2_7" function="internal">
        <lane id=":J2_7_0" index="0" speed="6.51" length="9.03" width="3.20" shape="251.60,-10.40 251.95,-7.95 253.00,-6.20 254.75,-5.15 257.20,-4.80"/>
    </edge>
    <edge id=":J2_8" function="internal">
        <lane id=":J2_8_0" index="0" speed="13.89" length="20.80" width="3.20" shape="251.60,-10.40 251.60,10.40"/>
    </edge>
    <edge id=":J2_9" function="internal">
        <lane id=":J2_9_0" index="0" speed="8.67" length="5.56" width="3.20" shape="251.60,-10.40 251.05,-5.15 250.94,-4.89"/>
    </edge>
    <edge id=":J2_16" function="internal">
        <lane id=":J2_16_0" index="0" speed="8.67" length="11.29" width="3.20" shape="250.94,-4.89 249.40,-1.40 246.65,0.85 242.80,1.60"/>
    </edge>
    <edge id=":J2_10" function="internal">
        <lane id=":J2_10_0" index="0" speed="6.51" length="9.03" width="3.20" shape="242.80,-4.80 245.25,-5.15 247.00,-6.20 248.05,-7.95 248.40,-10.40"/>
    </edge>
    <edge id=":J2_11" function="internal">
        <lane id=":J2_11_0" index="0" speed="13.89" length="14.40" width="3.20" shape="242.80,-4.80 257.20,-4.80"/>
        <lane id=":J2_11_1" index="1" speed="13.89" length="14.40" width="3.20" shape="242.80,-1.60 257.20,-1.60"/>
    </edge>
    <edge id=":J2_13" function="internal">
        <lane id=":J2_13_0" index="0" speed="8.67" length="3.71" width="3.20" shape="242.80,-1.60 246.44,-0.89"/>
    </edge>
    <edge id=":J2_17" function="internal">
        <lane id=":J2_17_0" index="0" speed="8.67" length="13.14" width="3.20" shape="246.44,-0.89 246.65,-0.85 249.40,1.40 251.05,5.15 251.60,10.40"/>
    </edge>
    <edge id=":J3_0" function="internal">
        <lane id=":J3_0_0" index="0" speed="6.51" length="9.03" width="3.20" shape="498.40,10.40 498.05,7.95 497.00,6.20 495.25,5.15 492.80,4.80"/>
    </edge>
    <edge id=":J3_1" function="internal">
        <lane id=":J3_1_0" index="0" speed="13.89" length="20.80" width="3.20" shape="498.40,10.40 498.40,-10.40"/>
    </edge>
    <edge id=":J3_2" function="internal">
        <lane id=":J3_2_0" index="0" speed="8.67" length="5.56" width="3.20" shape="498.40,10.40 498.95,5.15 499.06,4.89"/>
    </edge>
    <edge id=":J3_14" function="internal">
        <lane id=":J3_14_0" index="0" speed="8.67" length="11.29" width="3.20" shape="499.06,4.89 500.60,1.40 503.35,-0.85 507.20,-1.60"/>
    </edge>
    <edge id=":J3_3" function="internal">
        <lane id=":J3_3_0" index="0" speed="6.51" length="9.03" width="3.20" shape="507.20,4.80 504.75,5.15 503.00,6.20 501.95,7.95 501.60,10.40"/>
    </edge>
    <edge id=":J3_4" function="internal">
        <lane id=":J3_4_0" index="0" speed="13.89" length="14.40" width="3.20" shape="507.20,4.80 492.80,4.80"/>
        <lane id=":J3_4_1" index="1" speed="13.89" length="14.40" width="3.20" shape="507.20,1.60 492.80,1.60"/>
    </edge>
    <edge id=":J3_6" function="internal">
        <lane id=":J3_6_0" index="0" speed="8.67" length="3.71" width="3.20" shape="507.20,1.60 503.56,0.89"/>
    </edge>
    <edge id=":J3_15" function="internal">
        <lane id=":J3_15_0" index="0" speed="8.67" length="13.14" width="3.20" shape="503.56,0.89 503.35,0.85 500.60,-1.40 498.95,-5.15 498.40,-10.40"/>
    </edge>
    <edge id=":J3_7" function="internal">
        <lane id=":J3_7_0" index="0" speed="6.51" length="9.03" width="3.20" shape="501.60,-10.40 501.95,-7.95 503.00,-6.20 504.75,-5.15 507.20,-4.80"/>
    </edge>
    <edge id=":J3_8" function="internal">
        <lane id=":J3_8_0" index="0" speed="13.89" length="20.80" width="3.20" shape="501.60,-10.40 501.60,10.40"/>
    </edge>
    <edge id=":J3_9" function="internal">
        <lane id=":J3_9_0" index="0" speed="8.67" length="5.56" width="3.20" shape="501.60,-10.40 501.05,-5.15 500.94,-4.89"/>
    </edge>
    <edge id=":J3_16" function="internal">
        <lane id=":J3_16_0" index="0" speed="8.67" length="11.29" width="3.20" shape="500.94,-4.89 499.40,-1.40 496.65,0.85 492.80,1.60"/>
    </edge>
    <edge id=":J3_10" function="internal">
        <lane id=":J3_10_0" index="0" speed="6.51" length="9.03" width="3.20" shape="492.80,-4.80 495.25,-5.15 497.00,-6.20 498.05,-7.95 498.40,-10.40"/>
    </edge>
    <edge id=":J3_11" function="internal">
        <lane id=":J3_11_0" index="0" speed="13.89" length="14.40" width="3.20" shape="492.80,-4.80 507.20,-4.80"/>
        <lane id=":J3_11_1" index="1" speed="13.89" length="14.40" width="3.20" shape="492.80,-1.60 507.20,-1.60"/>
    </edge>
    <edge id=":J3_13" function="internal">
        <lane id=":J3_13_0" index="0" speed="8.67" length="3.71" width="3.20" shape="492.80,-1.60 496.44,-0.89"/>
    </edge>
    <edge id=":J3_17" function="internal">
        <lane id=":J3_17_0" index="0" speed="8.67" length="13.14" width="3.20" shape="496.44,-0.89 496.65,-0.85 499.40,1.40 501.05,5.15 501.60,10.40"/>
    </edge>

    <edge id="E_J3" from="E" to="J3" priority="3">
        <lane id="E_J3_0" index="0" speed="13.89" length="292.80" width="3.20" shape="800.00,4.80 507.20,4.80"/>
        <lane id="E_J3_1" index="1" speed="13.89" length="292.80" width="3.20" shape="800.00,1.60 507.20,1.60"/>
    </edge>
    <edge id="J1_J2" from="J1" to="J2" priority="3">
        <lane id="J1_J2_0" index="0" speed="13.89" length="235.60" width="3.20" shape="7.20,-4.80 242.80,-4.80"/>
        <lane id="J1_J2_1" index="1" speed="13.89" length="235.60" width="3.20" shape="7.20,-1.60 242.80,-1.60"/>
    </edge>
    <edge id="J1_N1" from="J1" to="N1" priority="1">
        <lane id="J1_N1_0" index="0" speed="13.89" length="139.60" width="3.20" shape="1.60,10.40 1.60,150.00"/>
    </edge>
    <edge id="J1_S1" from="J1" to="S1" priority="1">
        <lane id="J1_S1_0" index="0" speed="13.89" length="139.60" width="3.20" shape="-1.60,-10.40 -1.60,-150.00"/>
    </edge>
    <edge id="J1_W" from="J1" to="W" priority="3">
        <lane id="J1_W_0" index="0" speed="13.89" length="292.80" width="3.20" shape="-7.20,4.80 -300.00,4.80"/>
        <lane id="J1_W_1" index="1" speed="13.89" length="292.80" width="3.20" shape="-7.20,1.60 -300.00,1.60"/>
    </edge>
    <edge id="J2_J1" from="J2" to="J1" priority="3">
        <lane id="J2_J1_0" index="0" speed="13.89" length="235.60" width="3.20" shape="242.80,4.80 7.20,4.80"/>
        <lane id="J2_J1_1" index="1" speed="13.89" length="235.60" width="3.20" shape="242.80,1.60 7.20,1.60"/>
    </edge>
    <edge id="J2_J3" from="J2" to="J3" priority="3">
        <lane id="J2_J3_0" index="0" speed="13.89" length="235.60" width="3.20" shape="257.20,-4.80 492.80,-4.80"/>
        <lane id="J2_J3_1" index="1" speed="13.89" length="235.60" width="3.20" shape="257.20,-1.60 492.80,-1.60"/>
    </edge>
    <edge id="J2_N2" from="J2" to="N2" priority="1">
        <lane id="J2_N2_0" index="0" speed="13.89" length="139.60" width="3.20" shape="251.60,10.40 251.60,150.00"/>
    </edge>
    <edge id="J2_S2" from="J2" to="S2" priority="1">
        <lane id="J2_S2_0" index="0" speed="13.89" length="139.60" width="3.20" shape="248.40,-10.40 248.40,-150.00"/>
    </edge>
    <edge id="J3_E" from="J3" to="E" priority="3">
        <lane id="J3_E_0" index="0" speed="13.89" length="292.80" width="3.20" shape="507.20,-4.80 800.00,-4.80"/>
        <lane id="J3_E_1" index="1" speed="13.89" length="292.80" width="3.20" shape="507.20,-1.60 800.00,-1.60"/>
    </edge>
    <edge id="J3_J2" from="J3" to="J2" priority="3">
        <lane id="J3_J2_0" index="0" speed="13.89" length="235.60" width="3.20" shape="492.80,4.80 257.20,4.80"/>
        <lane id="J3_J2_1" index="1" speed="13.89" length="235.60" width="3.20" shape="492.80,1.60 257.20,1.60"/>
    </edge>
    <edge id="J3_N3" from="J3" to="N3" priority="1">
        <lane id="J3_N3_0" index="0" speed="13.89" length="139.60" width="3.20" shape="501.60,10.40 501.60,150.00"/>
    </edge>
    <edge id="J3_S3" from="J3" to="S3" priority="1">
        <lane id="J3_S3_0" index="0" speed="13.89" length="139.60" width="3.20" shape="498.40,-10.40 498.40,-150.00"/>
    </edge>
    <edge id="N1_J1" from="N1" to="J1" priority="1">
        <lane id="N1_J1_0" index="0" speed="13.89" length="139.60" width="3.20" shape="-1.60,150.00 -1.60,10.40"/>
    </edge>
    <edge id="N2_J2" from="N2" to="J2" priority="1">
        <lane id="N2_J2_0" index="0" speed="13.89" length="139.60" width="3.20" shape="248.40,150.00 248.40,10.40"/>
    </edge>
    <edge id="N3_J3" from="N3" to="J3" priority="1">
        <lane id="N3_J3_0" index="0" speed="13.89" length="139.60" width="3.20" shape="498.40,150.00 498.40,10.40"/>
    </edge>
    <edge id="S1_J1" from="S1" to="J1" priority="1">
        <lane id="S1_J1_0" index="0" speed="13.89" length="139.60" width="3.20" shape="1.60,-150.00 1.60,-10.40"/>
    </edge>
    <edge id="S2_J2" from="S2" to="J2" priority="1">
        <lane id="S2_J2_0" index="0" speed="13.89" length="139.60" width="3.20" shape="251.60,-150.00 251.60,-10.40"/>
    </edge>
    <edge id="S3_J3" from="S3" to="J3" priority="1">
        <lane id="S3_J3_0" index="0" speed="13.89" length="139.60" width="3.20" shape="501.60,-150.00 501.60,-10.40"/>
    </edge>
    <edge id="W_J1" from="W" to="J1" priority="3">
        <lane id="W_J1_0" index="0" speed="13.89" length="292.80" width="3.20" shape="-300.00,-4.80 -7.20,-4.80"/>
        <lane id="W_J1_1" index="1" speed="13.89" length="292.80" width="3.20" shape="-300.00,-1.60 -7.20,-1.60"/>
    </edge>

    <tlLogic id="J1" type="static" programID="0" offset="0">
        <phase duration="35" state="rrrGGGgrrrGGGg" name="arterial_green"/>
        <phase duration="3"  state="rrryyyyrrryyyy" name="arterial_yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrr" name="all_red_1"/>
        <phase duration="15" state="GGgrrrrGGgrrrr" name="cross_green"/>
        <phase duration="3"  state="yyyrrrryyyrrrr" name="cross_yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrr" name="all_red_2"/>
    </tlLogic>
    <tlLogic id="J2" type="static" programID="0" offset="18">
        <phase duration="35" state="rrrGGGgrrrGGGg" name="arterial_green"/>
        <phase duration="3"  state="rrryyyyrrryyyy" name="arterial_yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrr" name="all_red_1"/>
        <phase duration="15" state="GGgrrrrGGgrrrr" name="cross_green"/>
        <phase duration="3"  state="yyyrrrryyyrrrr" name="cross_yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrr" name="all_red_2"/>
    </tlLogic>
    <tlLogic id="J3" type="static" programID="0" offset="36">
        <phase duration="35" state="rrrGGGgrrrGGGg" name="arterial_green"/>
        <phase duration="3"  state="rrryyyyrrryyyy" name="arterial_yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrr" name="all_red_1"/>
        <phase duration="15" state="GGgrrrrGGgrrrr" name="cross_green"/>
        <phase duration="3"  state="yyyrrrryyyrrrr" name="cross_yellow"/>
        <phase duration="2"  state="rrrrrrrrrrrrrr" name="all_red_2"/>
    </tlLogic>

    <junction id="E" type="dead_end" x="800.00" y="0.00" incLanes="J3_E_0 J3_E_1" intLanes="" shape="800.00,0.00 800.00,-6.40 800.00,0.00"/>
    <junction id="J1" type="traffic_light" x="0.00" y="0.00" incLanes="N1_J1_0 J2_J1_0 J2_J1_1 S1_J1_0 W_J1_0 W_J1_1" intLanes=":J1_0_0 :J1_1_0 :J1_14_0 :J1_3_0 :J1_4_0 :J1_4_1 :J1_15_0 :J1_7_0 :J1_8_0 :J1_16_0 :J1_10_0 :J1_11_0 :J1_11_1 :J1_17_0" shape="-3.20,10.40 3.20,10.40 3.64,8.18 4.20,7.40 4.98,6.84 5.98,6.51 7.20,6.40 7.20,-6.40 4.98,-6.84 4.20,-7.40 3.64,-8.18 3.31,-9.18 3.20,-10.40 -3.20,-10.40 -3.64,-8.18 -4.20,-7.40 -4.98,-6.84 -5.98,-6.51 -7.20,-6.40 -7.20,6.40 -4.98,6.84 -4.20,7.40 -3.64,8.18 -3.31,9.18">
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
    <junction id="J2" type="traffic_light" x="250.00" y="0.00" incLanes="N2_J2_0 J3_J2_0 J3_J2_1 S2_J2_0 J1_J2_0 J1_J2_1" intLanes=":J2_0_0 :J2_1_0 :J2_14_0 :J2_3_0 :J2_4_0 :J2_4_1 :J2_15_0 :J2_7_0 :J2_8_0 :J2_16_0 :J2_10_0 :J2_11_0 :J2_11_1 :J2_17_0" shape="246.80,10.40 253.20,10.40 253.64,8.18 254.20,7.40 254.98,6.84 255.98,6.51 257.20,6.40 257.20,-6.40 254.98,-6.84 254.20,-7.40 253.64,-8.18 253.31,-9.18 253.20,-10.40 246.80,-10.40 246.36,-8.18 245.80,-7.40 245.02,-6.84 244.02,-6.51 242.80,-6.40 242.80,6.40 245.02,6.84 245.80,7.40 246.36,8.18 246.69,9.18">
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
    <junction id="J3" type="traffic_light" x="500.00" y="0.00" incLanes="N3_J3_0 E_J3_0 E_J3_1 S3_J3_0 J2_J3_0 J2_J3_1" intLanes=":J3_0_0 :J3_1_0 :J3_14_0 :J3_3_0 :J3_4_0 :J3_4_1 :J3_15_0 :J3_7_0 :J3_8_0 :J3_16_0 :J3_10_0 :J3_11_0 :J3_11_1 :J3_17_0" shape="496.80,10.40 503.20,10.40 503.64,8.18 504.20,7.40 504.98,6.84 505.98,6.51 507.20,6.40 507.20,-6.40 504.98,-6.84 504.20,-7.40 503.64,-8.18 503.31,-9.18 503.20,-10.40 496.80,-10.40 496.36,-8.18 495.80,-7.40 495.02,-6.84 494.02,-6.51 492.80,-6.40 492.80,6.40 495.02,6.84 495.80,7.40 496.36,8.18 496.69,9.18">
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
    <junction id="N1" type="dead_end" x="0.00" y="150.00" incLanes="J1_N1_0" intLanes="" shape="0.00,150.00 3.20,150.00 0.00,150.00"/>
    <junction id="N2" type="dead_end" x="250.00" y="150.00" incLanes="J2_N2_0" intLanes="" shape="250.00,150.00 253.20,150.00 250.00,150.00"/>
    <junction id="N3" type="dead_end" x="500.00" y="150.00" incLanes="J3_N3_0" intLanes="" shape="500.00,150.00 503.20,150.00 500.00,150.00"/>
    <junction id="S1" type="dead_end" x="0.00" y="-150.00" incLanes="J1_S1_0" intLanes="" shape="0.00,-150.00 -3.20,-150.00 0.00,-150.00"/>
    <junction id="S2" type="dead_end" x="250.00" y="-150.00" incLanes="J2_S2_0" intLanes="" shape="250.00,-150.00 246.80,-150.00 250.00,-150.00"/>
    <junction id="S3" type="dead_end" x="500.00" y="-150.00" incLanes="J3_S3_0" intLanes="" shape="500.00,-150.00 496.80,-150.00 500.00,-150.00"/>
    <junction id="W" type="dead_end" x="-300.00" y="0.00" incLanes="J1_W_0 J1_W_1" intLanes="" shape="-300.00,0.00 -300.00,6.40 -300.00,0.00"/>

    <junction id=":J1_14_0" type="internal" x="-0.94" y="4.89" incLanes=":J1_2_0 S1_J1_0" intLanes=":J1_4_0 :J1_4_1 :J1_6_0 :J1_7_0 :J1_8_0 :J1_11_0 :J1_11_1 :J1_13_0"/>
    <junction id=":J1_15_0" type="internal" x="3.56" y="0.89" incLanes=":J1_6_0 W_J1_0 W_J1_1" intLanes=":J1_1_0 :J1_2_0 :J1_8_0 :J1_9_0 :J1_10_0 :J1_11_0 :J1_11_1"/>
    <junction id=":J1_16_0" type="internal" x="0.94" y="-4.89" incLanes=":J1_9_0 N1_J1_0" intLanes=":J1_0_0 :J1_1_0 :J1_4_0 :J1_4_1 :J1_6_0 :J1_11_0 :J1_11_1 :J1_13_0"/>
    <junction id=":J1_17_0" type="internal" x="-3.56" y="-0.89" incLanes=":J1_13_0 J2_J1_0 J2_J1_1" intLanes=":J1_1_0 :J1_2_0 :J1_3_0 :J1_4_0 :J1_4_1 :J1_8_0 :J1_9_0"/>
    <junction id=":J2_14_0" type="internal" x="249.06" y="4.89" incLanes=":J2_2_0 S2_J2_0" intLanes=":J2_4_0 :J2_4_1 :J2_6_0 :J2_7_0 :J2_8_0 :J2_11_0 :J2_11_1 :J2_13_0"/>
    <junction id=":J2_15_0" type="internal" x="253.56" y="0.89" incLanes=":J2_6_0 J1_J2_0 J1_J2_1" intLanes=":J2_1_0 :J2_2_0 :J2_8_0 :J2_9_0 :J2_10_0 :J2_11_0 :J2_11_1"/>
    <junction id=":J2_16_0" type="internal" x="250.94" y="-4.89" incLanes=":J2_9_0 N2_J2_0" intLanes=":J2_0_0 :J2_1_0 :J2_4_0 :J2_4_1 :J2_6_0 :J2_11_0 :J2_11_1 :J2_13_0"/>
    <junction id=":J2_17_0" type="internal" x="246.44" y="-0.89" incLanes=":J2_13_0 J3_J2_0 J3_J2_1" intLanes=":J2_1_0 :J2_2_0 :J2_3_0 :J2_4_0 :J2_4_1 :J2_8_0 :J2_9_0"/>
    <junction id=":J3_14_0" type="internal" x="499.06" y="4.89" incLanes=":J3_2_0 S3_J3_0" intLanes=":J3_4_0 :J3_4_1 :J3_6_0 :J3_7_0 :J3_8_0 :J3_11_0 :J3_11_1 :J3_13_0"/>
    <junction id=":J3_15_0" type="internal" x="503.56" y="0.89" incLanes=":J3_6_0 J2_J3_0 J2_J3_1" intLanes=":J3_1_0 :J3_2_0 :J3_8_0 :J3_9_0 :J3_10_0 :J3_11_0 :J3_11_1"/>
    <junction id=":J3_16_0" type="internal" x="500.94" y="-4.89" incLanes=":J3_9_0 N3_J3_0" intLanes=":J3_0_0 :J3_1_0 :J3_4_0 :J3_4_1 :J3_6_0 :J3_11_0 :J3_11_1 :J3_13_0"/>
    <junction id=":J3_17_0" type="internal" x="496.44" y="-0.89" incLanes=":J3_13_0 E_J3_0 E_J3_1" intLanes=":J3_1_0 :J3_2_0 :J3_3_0 :J3_4_0 :J3_4_1 :J3_8_0 :J3_9_0"/>

    <connection from="E_J3" to="J3_N3" fromLane="0" toLane="0" via=":J3_3_0" tl="J3" linkIndex="3" dir="r" state="O"/>
    <connection from="E_J3" to="J3_J2" fromLane="0" toLane="0" via=":J3_4_0" tl="J3" linkIndex="4" dir="s" state="O"/>
    <connection from="E_J3" to="J3_J2" fromLane="1" toLane="1" via=":J3_4_1" tl="J3" linkIndex="5" dir="s" state="O"/>
    <connection from="E_J3" to="J3_S3" fromLane="1" toLane="0" via=":J3_6_0" tl="J3" linkIndex="6" dir="l" state="o"/>
    <connection from="J1_J2" to="J2_S2" fromLane="0" toLane="0" via=":J2_10_0" tl="J2" linkIndex="10" dir="r" state="O"/>
    <connection from="J1_J2" to="J2_J3" fromLane="0" toLane="0" via=":J2_11_0" tl="J2" linkIndex="11" dir="s" state="O"/>
    <connection from="J1_J2" to="J2_J3" fromLane="1" toLane="1" via=":J2_11_1" tl="J2" linkIndex="12" dir="s" state="O"/>
    <connection from="J1_J2" to="J2_N2" fromLane="1" toLane="0" via=":J2_13_0" tl="J2" linkIndex="13" dir="l" state="o"/>
    <connection from="J2_J1" to="J1_N1" fromLane="0" toLane="0" via=":J1_3_0" tl="J1" linkIndex="3" dir="r" state="O"/>
    <connection from="J2_J1" to="J1_W" fromLane="0" toLane="0" via=":J1_4_0" tl="J1" linkIndex="4" dir="s" state="O"/>
    <connection from="J2_J1" to="J1_W" fromLane="1" toLane="1" via=":J1_4_1" tl="J1" linkIndex="5" dir="s" state="O"/>
    <connection from="J2_J1" to="J1_S1" fromLane="1" toLane="0" via=":J1_6_0" tl="J1" linkIndex="6" dir="l" state="o"/>
    <connection from="J2_J3" to="J3_S3" fromLane="0" toLane="0" via=":J3_10_0" tl="J3" linkIndex="10" dir="r" state="O"/>
    <connection from="J2_J3" to="J3_E" fromLane="0" toLane="0" via=":J3_11_0" tl="J3" linkIndex="11" dir="s" state="O"/>
    <connection from="J2_J3" to="J3_E" fromLane="1" toLane="1" via=":J3_11_1" tl="J3" linkIndex="12" dir="s" state="O"/>
    <connection from="J2_J3" to="J3_N3" fromLane="1" toLane="0" via=":J3_13_0" tl="J3" linkIndex="13" dir="l" state="o"/>
    <connection from="J3_J2" to="J2_N2" fromLane="0" toLane="0" via=":J2_3_0" tl="J2" linkIndex="3" dir="r" state="O"/>
    <connection from="J3_J2" to="J2_J1" fromLane="0" toLane="0" via=":J2_4_0" tl="J2" linkIndex="4" dir="s" state="O"/>
    <connection from="J3_J2" to="J2_J1" fromLane="1" toLane="1" via=":J2_4_1" tl="J2" linkIndex="5" dir="s" state="O"/>
    <connection from="J3_J2" to="J2_S2" fromLane="1" toLane="0" via=":J2_6_0" tl="J2" linkIndex="6" dir="l" state="o"/>
    <connection from="N1_J1" to="J1_W" fromLane="0" toLane="0" via=":J1_0_0" tl="J1" linkIndex="0" dir="r" state="o"/>
    <connection from="N1_J1" to="J1_S1" fromLane="0" toLane="0" via=":J1_1_0" tl="J1" linkIndex="1" dir="s" state="o"/>
    <connection from="N1_J1" to="J1_J2" fromLane="0" toLane="1" via=":J1_2_0" tl="J1" linkIndex="2" dir="l" state="o"/>
    <connection from="N2_J2" to="J2_J1" fromLane="0" toLane="0" via=":J2_0_0" tl="J2" linkIndex="0" dir="r" state="o"/>
    <connection from="N2_J2" to="J2_S2" fromLane="0" toLane="0" via=":J2_1_0" tl="J2" linkIndex="1" dir="s" state="o"/>
    <connection from="N2_J2" to="J2_J3" fromLane="0" toLane="1" via=":J2_2_0" tl="J2" linkIndex="2" dir="l" state="o"/>
    <connection from="N3_J3" to="J3_J2" fromLane="0" toLane="0" via=":J3_0_0" tl="J3" linkIndex="0" dir="r" state="o"/>
    <connection from="N3_J3" to="J3_S3" fromLane="0" toLane="0" via=":J3_1_0" tl="J3" linkIndex="1" dir="s" state="o"/>
    <connection from="N3_J3" to="J3_E" fromLane="0" toLane="1" via=":J3_2_0" tl="J3" linkIndex="2" dir="l" state="o"/>
    <connection from="S1_J1" to="J1_J2" fromLane="0" toLane="0" via=":J1_7_0" tl="J1" linkIndex="7" dir="r" state="o"/>
    <connection from="S1_J1" to="J1_N1" fromLane="0" toLane="0" via=":J1_8_0" tl="J1" linkIndex="8" dir="s" state="o"/>
    <connection from="S1_J1" to="J1_W" fromLane="0" toLane="1" via=":J1_9_0" tl="J1" linkIndex="9" dir="l" state="o"/>
    <connection from="S2_J2" to="J2_J3" fromLane="0" toLane="0" via=":J2_7_0" tl="J2" linkIndex="7" dir="r" state="o"/>
    <connection from="S2_J2" to="J2_N2" fromLane="0" toLane="0" via=":J2_8_0" tl="J2" linkIndex="8" dir="s" state="o"/>
    <connection from="S2_J2" to="J2_J1" fromLane="0" toLane="1" via=":J2_9_0" tl="J2" linkIndex="9" dir="l" state="o"/>
    <connection from="S3_J3" to="J3_E" fromLane="0" toLane="0" via=":J3_7_0" tl="J3" linkIndex="7" dir="r" state="o"/>
    <connection from="S3_J3" to="J3_N3" fromLane="0" toLane="0" via=":J3_8_0" tl="J3" linkIndex="8" dir="s" state="o"/>
    <connection from="S3_J3" to="J3_J2" fromLane="0" toLane="1" via=":J3_9_0" tl="J3" linkIndex="9" dir="l" state="o"/>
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
    <connection from=":J2_2" to="J2_J3" fromLane="0" toLane="1" via=":J2_14_0" dir="l" state="m"/>
    <connection from=":J2_14" to="J2_J3" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":J2_3" to="J2_N2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J2_4" to="J2_J1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J2_4" to="J2_J1" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":J2_6" to="J2_S2" fromLane="0" toLane="0" via=":J2_15_0" dir="l" state="m"/>
    <connection from=":J2_15" to="J2_S2" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J2_7" to="J2_J3" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J2_8" to="J2_N2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J2_9" to="J2_J1" fromLane="0" toLane="1" via=":J2_16_0" dir="l" state="m"/>
    <connection from=":J2_16" to="J2_J1" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":J2_10" to="J2_S2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J2_11" to="J2_J3" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J2_11" to="J2_J3" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":J2_13" to="J2_N2" fromLane="0" toLane="0" via=":J2_17_0" dir="l" state="m"/>
    <connection from=":J2_17" to="J2_N2" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J3_0" to="J3_J2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J3_1" to="J3_S3" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J3_2" to="J3_E" fromLane="0" toLane="1" via=":J3_14_0" dir="l" state="m"/>
    <connection from=":J3_14" to="J3_E" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":J3_3" to="J3_N3" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J3_4" to="J3_J2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J3_4" to="J3_J2" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":J3_6" to="J3_S3" fromLane="0" toLane="0" via=":J3_15_0" dir="l" state="m"/>
    <connection from=":J3_15" to="J3_S3" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J3_7" to="J3_E" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J3_8" to="J3_N3" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J3_9" to="J3_J2" fromLane="0" toLane="1" via=":J3_16_0" dir="l" state="m"/>
    <connection from=":J3_16" to="J3_J2" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":J3_10" to="J3_S3" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J3_11" to="J3_E" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J3_11" to="J3_E" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":J3_13" to="J3_N3" fromLane="0" toLane="0" via=":J3_17_0" dir="l" state="m"/>
    <connection from=":J3_17" to="J3_N3" fromLane="0" toLane="0" dir="l" state="M"/>

</net>
