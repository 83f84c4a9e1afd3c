<?xml version="1.0" encoding="UTF-8"?>
<!-- A bus on S_in_0 departing with the ego (t=20 s, ego on S_in_1 at 5 m), 10 m ahead of it, at the same speed. -->
<routes>
    <vType id="suite_bus" vClass="bus" length="12.0" width="2.55" height="3.2" accel="1.2" decel="4.0"/>
    <vehicle id="suite_bus_beside" type="suite_bus" depart="20.00" departLane="0" departPos="27" departSpeed="13.0">
        <route edges="S_in N_out"/>
    </vehicle>
</routes>
