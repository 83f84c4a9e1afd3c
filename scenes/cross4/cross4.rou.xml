<?xml version="1.0" encoding="UTF-8"?>
<!-- Mixed demand for one hour. Heights are real: trucks and buses occlude signal heads in rendering. -->
<routes>
    <vType id="car" vClass="passenger" length="4.5" width="1.8" height="1.5" color="0.7,0.7,0.75"/>
    <vType id="van" vClass="delivery" length="5.5" width="2.0" height="2.4" color="0.9,0.9,0.9"/>
    <vType id="truck" vClass="truck" length="12.0" width="2.5" height="3.8" accel="1.2" decel="4.0" maxSpeed="25"/>
    <vType id="bus" vClass="bus" length="12.0" width="2.55" height="3.2" accel="1.2" decel="4.0"/>
    <vTypeDistribution id="mix" vTypes="car van truck bus" probabilities="0.72 0.12 0.10 0.06"/>
    <route id="r_N_W" edges="N_in W_out"/>
    <route id="r_N_S" edges="N_in S_out"/>
    <route id="r_N_E" edges="N_in E_out"/>
    <route id="r_E_N" edges="E_in N_out"/>
    <route id="r_E_W" edges="E_in W_out"/>
    <route id="r_E_S" edges="E_in S_out"/>
    <route id="r_S_E" edges="S_in E_out"/>
    <route id="r_S_N" edges="S_in N_out"/>
    <route id="r_S_W" edges="S_in W_out"/>
    <route id="r_W_S" edges="W_in S_out"/>
    <route id="r_W_E" edges="W_in E_out"/>
    <route id="r_W_N" edges="W_in N_out"/>
    <flow id="N_W" type="mix" route="r_N_W" begin="0" end="3600" vehsPerHour="90" departLane="best" departSpeed="max"/>
    <flow id="N_S" type="mix" route="r_N_S" begin="0" end="3600" vehsPerHour="420" departLane="best" departSpeed="max"/>
    <flow id="N_E" type="mix" route="r_N_E" begin="0" end="3600" vehsPerHour="110" departLane="best" departSpeed="max"/>
    <flow id="E_N" type="mix" route="r_E_N" begin="0" end="3600" vehsPerHour="90" departLane="best" departSpeed="max"/>
    <flow id="E_W" type="mix" route="r_E_W" begin="0" end="3600" vehsPerHour="420" departLane="best" departSpeed="max"/>
    <flow id="E_S" type="mix" route="r_E_S" begin="0" end="3600" vehsPerHour="110" departLane="best" departSpeed="max"/>
    <flow id="S_E" type="mix" route="r_S_E" begin="0" end="3600" vehsPerHour="90" departLane="best" departSpeed="max"/>
    <flow id="S_N" type="mix" route="r_S_N" begin="0" end="3600" vehsPerHour="420" departLane="best" departSpeed="max"/>
    <flow id="S_W" type="mix" route="r_S_W" begin="0" end="3600" vehsPerHour="110" departLane="best" departSpeed="max"/>
    <flow id="W_S" type="mix" route="r_W_S" begin="0" end="3600" vehsPerHour="90" departLane="best" departSpeed="max"/>
    <flow id="W_E" type="mix" route="r_W_E" begin="0" end="3600" vehsPerHour="420" departLane="best" departSpeed="max"/>
    <flow id="W_N" type="mix" route="r_W_N" begin="0" end="3600" vehsPerHour="110" departLane="best" departSpeed="max"/>
</routes>
