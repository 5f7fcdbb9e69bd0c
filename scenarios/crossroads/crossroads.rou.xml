<?xml version="1.0" encoding="UTF-8"?>
<!-- Background traffic for viewing the crossroads in sumo-gui (crossroads.sumocfg); `cosim run`
     makes its own along the ego's route. Types as cosim's (3GPP TR 37.885): car 5 x 2 x 1.6 m,
     truck 13 x 2.6 x 3 m, 20 % trucks. Every arm feeds the junction: straight on, left and
     right, Poisson arrivals of 300 veh/h per arm. -->
<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">
    <vTypeDistribution id="mix">
        <vType id="car" probability="0.8" vClass="passenger" guiShape="passenger" color="70,110,200"
               length="5.0" width="2.0" height="1.6" minGap="2.5" maxSpeed="50"/>
        <vType id="truck" probability="0.2" vClass="truck" guiShape="truck" color="200,90,40"
               length="13.0" width="2.6" height="3.0" minGap="2.5" maxSpeed="50"/>
    </vTypeDistribution>
    <flow id="w_e" type="mix" from="w_in" to="e_out" begin="0" end="3600" period="exp(0.0417)" departLane="best" departSpeed="max"/>
    <flow id="w_n" type="mix" from="w_in" to="n_out" begin="0" end="3600" period="exp(0.0417)" departLane="best" departSpeed="max"/>
    <flow id="e_w" type="mix" from="e_in" to="w_out" begin="0" end="3600" period="exp(0.0417)" departLane="best" departSpeed="max"/>
    <flow id="e_s" type="mix" from="e_in" to="s_out" begin="0" end="3600" period="exp(0.0417)" departLane="best" departSpeed="max"/>
    <flow id="s_n" type="mix" from="s_in" to="n_out" begin="0" end="3600" period="exp(0.0417)" departLane="best" departSpeed="max"/>
    <flow id="s_w" type="mix" from="s_in" to="w_out" begin="0" end="3600" period="exp(0.0417)" departLane="best" departSpeed="max"/>
    <flow id="n_s" type="mix" from="n_in" to="s_out" begin="0" end="3600" period="exp(0.0417)" departLane="best" departSpeed="max"/>
    <flow id="n_e" type="mix" from="n_in" to="e_out" begin="0" end="3600" period="exp(0.0417)" departLane="best" departSpeed="max"/>
</routes>
