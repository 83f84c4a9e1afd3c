<?xml version="1.0" encoding="UTF-8"?>
<!-- Arterial W-E at 70 km/h with two signalized 4-arm intersections J1, J2, 600 m apart.
     Outer arterial arms 560 m (about 550 m to the stop line, so a junction is in view from
     500 m and more); cross-street arms 175 m. Right-hand traffic. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <!-- signalized intersections -->
    <node id="J1" x="0.00"   y="0.00" type="traffic_light" tl="J1"/>
    <node id="J2" x="600.00" y="0.00" type="traffic_light" tl="J2"/>
    <!-- arterial ends -->
    <node id="W" x="-560.00" y="0.00" type="dead_end"/>
    <node id="E" x="1160.00" y="0.00" type="dead_end"/>
    <!-- cross-street ends -->
    <node id="N1" x="0.00"   y="175.00"  type="dead_end"/>
    <node id="S1" x="0.00"   y="-175.00" type="dead_end"/>
    <node id="N2" x="600.00" y="175.00"  type="dead_end"/>
    <node id="S2" x="600.00" y="-175.00" type="dead_end"/>
</nodes>
