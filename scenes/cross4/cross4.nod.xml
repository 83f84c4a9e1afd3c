<?xml version="1.0" encoding="UTF-8"?>
<!-- cross4: one 4-arm signalized intersection, arms 300 m long (>= 250 m approach after the junction area). -->
<nodes>
    <node id="C" x="0.0" y="0.0" type="traffic_light" tl="C"/>
    <node id="N" x="0.0" y="300.0" type="priority"/>
    <node id="E" x="300.0" y="0.0" type="priority"/>
    <node id="S" x="0.0" y="-300.0" type="priority"/>
    <node id="W" x="-300.0" y="0.0" type="priority"/>
</nodes>
