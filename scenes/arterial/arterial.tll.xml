<?xml version="1.0" encoding="UTF-8"?>
<!-- Fixed-time 2-phase programs for J1, J2 (cycle 90 s each):
       arterial green 55 s, yellow 4 s, all-red 2 s, cross green 24 s, yellow 3 s, all-red 2 s.

     Yellow by the usual rule y = t_r + v / (2 a), reaction time t_r = 1 s, deceleration a = 3 m/s^2:
       arterial, 70 km/h = 19.44 m/s: y = 1 + 19.44 / 6 = 4.24 s -> 4 s;
       cross street, 50 km/h = 13.89 m/s: y = 1 + 13.89 / 6 = 3.31 s -> 3 s.
     All-red 2 s after each yellow.

     Eastbound green wave at 70 km/h: 600 m / 19.44 m/s = 30.9 s, so J1 offset 0 and J2
     offset 31 s (arterial green at J1 starts at t = n*90, at J2 at t = 31 + n*90).

     Link indices, identical layout at both junctions Jk (w = upstream-west edge end,
     e = downstream-east edge end: J1: w=W, e=J2; J2: w=J1, e=E):
       idx  from lane    -> to lane       dir
        0   Nk_Jk_0      -> Jk_w_0        right
        1   Nk_Jk_0      -> Jk_Sk_0       straight
        2   Nk_Jk_0      -> Jk_e_1        left      (permissive, 'g')
        3   e_Jk_0       -> Jk_Nk_0       right
        4   e_Jk_0       -> Jk_w_0        straight
        5   e_Jk_1       -> Jk_w_1        straight
        6   e_Jk_1       -> Jk_Sk_0       left      (permissive, 'g')
        7   Sk_Jk_0      -> Jk_e_0        right
        8   Sk_Jk_0      -> Jk_Nk_0       straight
        9   Sk_Jk_0      -> Jk_w_1        left      (permissive, 'g')
       10   w_Jk_0       -> Jk_Sk_0       right
       11   w_Jk_0       -> Jk_e_0        straight
       12   w_Jk_1       -> Jk_e_1        straight
       13   w_Jk_1       -> Jk_Nk_0       left      (permissive, 'g')
     No right turn on red, no U-turns. -->
<tlLogics xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/tllogic_file.xsd">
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

    <!-- J1 -->
    <connection from="N1_J1" to="J1_W" fromLane="0" toLane="0" tl="J1" linkIndex="0"/>
    <connection from="N1_J1" to="J1_S1" fromLane="0" toLane="0" tl="J1" linkIndex="1"/>
    <connection from="N1_J1" to="J1_J2" fromLane="0" toLane="1" tl="J1" linkIndex="2"/>
    <connection from="J2_J1" to="J1_N1" fromLane="0" toLane="0" tl="J1" linkIndex="3"/>
    <connection from="J2_J1" to="J1_W" fromLane="0" toLane="0" tl="J1" linkIndex="4"/>
    <connection from="J2_J1" to="J1_W" fromLane="1" toLane="1" tl="J1" linkIndex="5"/>
    <connection from="J2_J1" to="J1_S1" fromLane="1" toLane="0" tl="J1" linkIndex="6"/>
    <connection from="S1_J1" to="J1_J2" fromLane="0" toLane="0" tl="J1" linkIndex="7"/>
    <connection from="S1_J1" to="J1_N1" fromLane="0" toLane="0" tl="J1" linkIndex="8"/>
    <connection from="S1_J1" to="J1_W" fromLane="0" toLane="1" tl="J1" linkIndex="9"/>
    <connection from="W_J1" to="J1_S1" fromLane="0" toLane="0" tl="J1" linkIndex="10"/>
    <connection from="W_J1" to="J1_J2" fromLane="0" toLane="0" tl="J1" linkIndex="11"/>
    <connection from="W_J1" to="J1_J2" fromLane="1" toLane="1" tl="J1" linkIndex="12"/>
    <connection from="W_J1" to="J1_N1" fromLane="1" toLane="0" tl="J1" linkIndex="13"/>

    <!-- J2 -->
    <connection from="N2_J2" to="J2_J1" fromLane="0" toLane="0" tl="J2" linkIndex="0"/>
    <connection from="N2_J2" to="J2_S2" fromLane="0" toLane="0" tl="J2" linkIndex="1"/>
    <connection from="N2_J2" to="J2_E" fromLane="0" toLane="1" tl="J2" linkIndex="2"/>
    <connection from="E_J2" to="J2_N2" fromLane="0" toLane="0" tl="J2" linkIndex="3"/>
    <connection from="E_J2" to="J2_J1" fromLane="0" toLane="0" tl="J2" linkIndex="4"/>
    <connection from="E_J2" to="J2_J1" fromLane="1" toLane="1" tl="J2" linkIndex="5"/>
    <connection from="E_J2" to="J2_S2" fromLane="1" toLane="0" tl="J2" linkIndex="6"/>
    <connection from="S2_J2" to="J2_E" fromLane="0" toLane="0" tl="J2" linkIndex="7"/>
    <connection from="S2_J2" to="J2_N2" fromLane="0" toLane="0" tl="J2" linkIndex="8"/>
    <connection from="S2_J2" to="J2_J1" fromLane="0" toLane="1" tl="J2" linkIndex="9"/>
    <connection from="J1_J2" to="J2_S2" fromLane="0" toLane="0" tl="J2" linkIndex="10"/>
    <connection from="J1_J2" to="J2_E" fromLane="0" toLane="0" tl="J2" linkIndex="11"/>
    <connection from="J1_J2" to="J2_E" fromLane="1" toLane="1" tl="J2" linkIndex="12"/>
    <connection from="J1_J2" to="J2_N2" fromLane="1" toLane="0" tl="J2" linkIndex="13"/>
</tlLogics>
