<?xml version="1.0" encoding="UTF-8"?>
<!-- Signalized T-junction: main road W-E, minor road from the south.
     Right-hand traffic. Junction C at the origin; arms 300 m long. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="C" x="0.00"    y="0.00"    type="traffic_light" tl="C"/>
    <node id="W" x="-300.00" y="0.00"    type="dead_end"/>
    <node id="E" x="300.00"  y="0.00"    type="dead_end"/>
    <node id="S" x="0.00"    y="-300.00" type="dead_end"/>
</nodes>
