<?xml version="1.0" encoding="UTF-8"?>
<!-- One slow truck on the left-turn lane S_in_2 ahead of the ego (which departs there at t=20 s):
     it queues at the red arrow and pulls away slowly when it turns green at t=35 s. -->
<routes>
    <vType id="suite_truck" vClass="truck" length="12.0" width="2.5" height="3.8" accel="0.8" decel="4.0" maxSpeed="25"/>
    <vehicle id="suite_truck_1" type="suite_truck" depart="12.00" departLane="2" departPos="5" departSpeed="13.0">
        <route edges="S_in W_out"/>
    </vehicle>
</routes>
