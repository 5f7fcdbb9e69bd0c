<?xml version="1.0" encoding="UTF-8"?>
<!-- Crossroads (issue 27): four arms of two 50 km/h lanes each way; the north arm
     curves right with a radius of 60 m. Source of crossroads.net.xml (make_net.sh). -->
<edges>
    <edge id="w_in" from="W" to="C" priority="1" numLanes="2" speed="13.89"/>
    <edge id="w_out" from="C" to="W" priority="1" numLanes="2" speed="13.89"/>
    <edge id="e_in" from="E" to="C" priority="1" numLanes="2" speed="13.89"/>
    <edge id="e_out" from="C" to="E" priority="1" numLanes="2" speed="13.89"/>
    <edge id="s_in" from="S" to="C" priority="1" numLanes="2" speed="13.89"/>
    <edge id="s_out" from="C" to="S" priority="1" numLanes="2" speed="13.89"/>
    <edge id="n_in" from="N" to="C" priority="1" numLanes="2" speed="13.89" shape="160.00,120.00 60.00,120.00 54.77,119.77 49.58,119.09 44.47,117.96 39.48,116.38 34.64,114.38 30.00,111.96 25.59,109.15 21.43,105.96 17.57,102.43 14.04,98.57 10.85,94.41 8.04,90.00 5.62,85.36 3.62,80.52 2.04,75.53 0.91,70.42 0.23,65.23 0.00,60.00 0.00,0.00"/>
    <edge id="n_out" from="C" to="N" priority="1" numLanes="2" speed="13.89" shape="0.00,0.00 0.00,60.00 0.23,65.23 0.91,70.42 2.04,75.53 3.62,80.52 5.62,85.36 8.04,90.00 10.85,94.41 14.04,98.57 17.57,102.43 21.43,105.96 25.59,109.15 30.00,111.96 34.64,114.38 39.48,116.38 44.47,117.96 49.58,119.09 54.77,119.77 60.00,120.00 160.00,120.00"/>
</edges>
