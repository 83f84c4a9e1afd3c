<?xml version="1.0" encoding="UTF-8"?>
<!-- A truck on E_in_0 about 25 m ahead of the ego (which departs at t=25 s at 5 m), same speed. -->
<routes>
    <vType id="suite_truck" vClass="truck" length="12.0" width="2.5" height="3.8" accel="1.2" decel="4.0" maxSpeed="25"/>
    <vehicle id="suite_truck_ahead" type="suite_truck" depart="25.00" departLane="0" departPos="42" departSpeed="13.0">
        <route edges="E_in W_out"/>
    </vehicle>
</routes>
