<?xml version="1.0" encoding="UTF-8"?>
<!-- Arterial W-E with three coordinated signalized 4-arm intersections J1, J2, J3,
     250 m apart. Outer arterial arms 300 m; cross-street arms 150 m. Right-hand traffic. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <!-- signalized intersections -->
    <node id="J1" x="0.00"   y="0.00" type="traffic_light" tl="J1"/>
    <node id="J2" x="250.00" y="0.00" type="traffic_light" tl="J2"/>
    <node id="J3" x="500.00" y="0.00" type="traffic_light" tl="J3"/>
    <!-- arterial ends -->
    <node id="W" x="-300.00" y="0.00" type="dead_end"/>
    <node id="E" x="800.00"  y="0.00" type="dead_end"/>
    <!-- cross-street ends -->
    <node id="N1" x="0.00"   y="150.00"  type="dead_end"/>
    <node id="S1" x="0.00"   y="-150.00" type="dead_end"/>
    <node id="N2" x="250.00" y="150.00"  type="dead_end"/>
    <node id="S2" x="250.00" y="-150.00" type="dead_end"/>
    <node id="N3" x="500.00" y="150.00"  type="dead_end"/>
    <node id="S3" x="500.00" y="-150.00" type="dead_end"/>
</nodes>
