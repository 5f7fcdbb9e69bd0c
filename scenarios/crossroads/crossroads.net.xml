<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-25 13:56:00 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="crossroads.nod.xml"/>
        <edge-files value="crossroads.edg.xml"/>
        <connection-files value="crossroads.con.xml"/>
        <tllogic-files value="crossroads.tll.xml"/>
    </input>

    <output>
        <output-file value="crossroads.net.xml"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <tls_building>
        <tls.default-type value="static"/>
    </tls_building>

    <junctions>
        <no-turnarounds value="true"/>
        <junctions.internal-link-detail value="20"/>
    </junctions>

    <report>
        <xml-validation value="never"/>
    </report>

</configuration>
-->

<net version="1.9" junctionCornerDetail="5" junctionLinkDetail="20" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="-200.00,-200.00,200.00,120.00" origBoundary="-200.00,-200.00,200.00,120.00" projParameter="!"/>

    <edge id=":C_0" function="internal">
        <lane id=":C_0_0" index="0" speed="6.53" length="9.09" shape="-4.80,10.40 -4.82,9.83 -4.86,9.28 -4.94,8.77 -5.05,8.29 -5.19,7.84 -5.36,7.42 -5.56,7.03 -5.79,6.68 -6.06,6.35 -6.35,6.06 -6.68,5.79 -7.03,5.56 -7.42,5.36 -7.84,5.19 -8.29,5.05 -8.77,4.94 -9.28,4.86 -9.83,4.82 -10.40,4.80"/>
    </edge>
    <edge id=":C_1" function="internal">
        <lane id=":C_1_0" index="0" speed="13.89" length="20.80" shape="-4.80,10.40 -4.80,-10.40"/>
        <lane id=":C_1_1" index="1" speed="13.89" length="20.80" shape="-1.60,10.40 -1.60,-10.40"/>
    </edge>
    <edge id=":C_3" function="internal">
        <lane id=":C_3_0" index="0" speed="9.29" length="5.02" shape="-1.60,10.40 -1.57,9.17 -1.47,8.01 -1.30,6.91 -1.07,5.88 -0.93,5.44"/>
    </edge>
    <edge id=":C_16" function="internal">
        <lane id=":C_16_0" index="0" speed="9.29" length="14.45" shape="-0.93,5.44 -0.77,4.92 -0.40,4.02 0.03,3.19 0.53,2.42 1.09,1.72 1.72,1.09 2.42,0.53 3.19,0.03 4.02,-0.40 4.92,-0.77 5.88,-1.07 6.91,-1.30 8.01,-1.47 9.17,-1.57 10.40,-1.60"/>
    </edge>
    <edge id=":C_4" function="internal">
        <lane id=":C_4_0" index="0" speed="6.53" length="9.09" shape="10.40,4.80 9.83,4.82 9.28,4.86 8.77,4.94 8.29,5.05 7.84,5.19 7.42,5.36 7.03,5.56 6.68,5.79 6.35,6.06 6.06,6.35 5.79,6.68 5.56,7.03 5.36,7.42 5.19,7.84 5.05,8.29 4.94,8.77 4.86,9.28 4.82,9.83 4.80,10.40"/>
    </edge>
    <edge id=":C_5" function="internal">
        <lane id=":C_5_0" index="0" speed="13.89" length="20.80" shape="10.40,4.80 -10.40,4.80"/>
        <lane id=":C_5_1" index="1" speed="13.89" length="20.80" shape="10.40,1.60 -10.40,1.60"/>
    </edge>
    <edge id=":C_7" function="internal">
        <lane id=":C_7_0" index="0" speed="9.29" length="5.02" shape="10.40,1.60 9.17,1.57 8.01,1.47 6.91,1.30 5.88,1.07 5.44,0.93"/>
    </edge>
    <edge id=":C_17" function="internal">
        <lane id=":C_17_0" index="0" speed="9.29" length="14.45" shape="5.44,0.93 4.92,0.77 4.02,0.40 3.19,-0.03 2.42,-0.53 1.72,-1.09 1.09,-1.72 0.53,-2.42 0.03,-3.19 -0.40,-4.02 -0.77,-4.92 -1.07,-5.88 -1.30,-6.91 -1.47,-8.01 -1.57,-9.17 -1.60,-10.40"/>
    </edge>
    <edge id=":C_8" function="internal">
        <lane id=":C_8_0" index="0" speed="6.53" length="9.09" shape="4.80,-10.40 4.82,-9.83 4.86,-9.28 4.94,-8.77 5.05,-8.29 5.19,-7.84 5.36,-7.42 5.56,-7.03 5.79,-6.68 6.06,-6.35 6.35,-6.06 6.68,-5.79 7.03,-5.56 7.42,-5.36 7.84,-5.19 8.29,-5.05 8.77,-4.94 9.28,-4.86 9.83,-4.82 10.40,-4.80"/>
    </edge>
    <edge id=":C_9" function="internal">
        <lane id=":C_9_0" index="0" speed="13.89" length="20.80" shape="4.80,-10.40 4.80,10.40"/>
        <lane id=":C_9_1" index="1" speed="13.89" length="20.80" shape="1.60,-10.40 1.60,10.40"/>
    </edge>
    <edge id=":C_11" function="internal">
        <lane id=":C_11_0" index="0" speed="9.29" length="5.02" shape="1.60,-10.40 1.57,-9.17 1.47,-8.01 1.30,-6.91 1.07,-5.88 0.93,-5.44"/>
    </edge>
    <edge id=":C_18" function="internal">
        <lane id=":C_18_0" index="0" speed="9.29" length="14.45" shape="0.93,-5.44 0.77,-4.92 0.40,-4.02 -0.03,-3.19 -0.53,-2.42 -1.09,-1.72 -1.72,-1.09 -2.42,-0.53 -3.19,-0.03 -4.02,0.40 -4.92,0.77 -5.88,1.07 -6.91,1.30 -8.01,1.47 -9.17,1.57 -10.40,1.60"/>
    </edge>
    <edge id=":C_12" function="internal">
        <lane id=":C_12_0" index="0" speed="6.53" length="9.09" shape="-10.40,-4.80 -9.83,-4.82 -9.28,-4.86 -8.77,-4.94 -8.29,-5.05 -7.84,-5.19 -7.42,-5.36 -7.03,-5.56 -6.68,-5.79 -6.35,-6.06 -6.06,-6.35 -5.79,-6.68 -5.56,-7.03 -5.36,-7.42 -5.19,-7.84 -5.05,-8.29 -4.94,-8.77 -4.86,-9.28 -4.82,-9.83 -4.80,-10.40"/>
    </edge>
    <edge id=":C_13" function="internal">
        <lane id=":C_13_0" index="0" speed="13.89" length="20.80" shape="-10.40,-4.80 10.40,-4.80"/>
        <lane id=":C_13_1" index="1" speed="13.89" length="20.80" shape="-10.40,-1.60 10.40,-1.60"/>
    </edge>
    <edge id=":C_15" function="internal">
        <lane id=":C_15_0" index="0" speed="9.29" length="5.02" shape="-10.40,-1.60 -9.17,-1.57 -8.01,-1.47 -6.91,-1.30 -5.88,-1.07 -5.44,-0.93"/>
    </edge>
    <edge id=":C_19" function="internal">
        <lane id=":C_19_0" index="0" speed="9.29" length="14.45" shape="-5.44,-0.93 -4.92,-0.77 -4.02,-0.40 -3.19,0.03 -2.42,0.53 -1.72,1.09 -1.09,1.72 -0.53,2.42 -0.03,3.19 0.40,4.02 0.77,4.92 1.07,5.88 1.30,6.91 1.47,8.01 1.57,9.17 1.60,10.40"/>
    </edge>

    <edge id="e_in" from="E" to="C" priority="1">
        <lane id="e_in_0" index="0" speed="13.89" length="189.60" shape="200.00,4.80 10.40,4.80"/>
        <lane id="e_in_1" index="1" speed="13.89" length="189.60" shape="200.00,1.60 10.40,1.60"/>
    </edge>
    <edge id="e_out" from="C" to="E" priority="1">
        <lane id="e_out_0" index="0" speed="13.89" length="189.60" shape="10.40,-4.80 200.00,-4.80"/>
        <lane id="e_out_1" index="1" speed="13.89" length="189.60" shape="10.40,-1.60 200.00,-1.60"/>
    </edge>
    <edge id="n_in" from="N" to="C" priority="1" shape="160.00,120.00 60.00,120.00 54.77,119.77 49.58,119.09 44.47,117.96 39.48,116.38 34.64,114.38 30.00,111.96 25.59,109.15 21.43,105.96 17.57,102.43 14.04,98.57 10.85,94.41 8.04,90.00 5.62,85.36 3.62,80.52 2.04,75.53 0.91,70.42 0.23,65.23 0.00,60.00 0.00,0.00">
        <lane id="n_in_0" index="0" speed="13.89" length="248.85" shape="160.00,124.80 59.89,124.80 54.35,124.56 48.75,123.82 43.22,122.60 37.84,120.89 32.61,118.73 27.60,116.12 22.83,113.09 18.34,109.64 14.17,105.83 10.36,101.66 6.91,97.17 3.88,92.40 1.27,87.39 -0.89,82.16 -2.60,76.78 -3.82,71.25 -4.56,65.65 -4.80,60.11 -4.80,10.40"/>
        <lane id="n_in_1" index="1" speed="13.89" length="248.85" shape="160.00,121.60 59.96,121.60 54.63,121.37 49.30,120.67 44.05,119.51 38.93,117.88 33.96,115.83 29.20,113.35 24.67,110.46 20.40,107.19 16.44,103.56 12.81,99.60 9.54,95.33 6.65,90.80 4.17,86.04 2.12,81.07 0.49,75.95 -0.67,70.70 -1.37,65.37 -1.60,60.04 -1.60,10.40"/>
    </edge>
    <edge id="n_out" from="C" to="N" priority="1" shape="0.00,0.00 0.00,60.00 0.23,65.23 0.91,70.42 2.04,75.53 3.62,80.52 5.62,85.36 8.04,90.00 10.85,94.41 14.04,98.57 17.57,102.43 21.43,105.96 25.59,109.15 30.00,111.96 34.64,114.38 39.48,116.38 44.47,117.96 49.58,119.09 54.77,119.77 60.00,120.00 160.00,120.00">
        <lane id="n_out_0" index="0" speed="13.89" length="238.79" shape="4.80,10.40 4.80,59.89 5.02,64.81 5.64,69.59 6.68,74.28 8.13,78.88 9.97,83.33 12.20,87.60 14.79,91.65 17.72,95.48 20.97,99.03 24.52,102.28 28.35,105.21 32.40,107.80 36.67,110.03 41.12,111.87 45.72,113.32 50.41,114.36 55.19,114.98 60.11,115.20 160.00,115.20"/>
        <lane id="n_out_1" index="1" speed="13.89" length="238.79" shape="1.60,10.40 1.60,59.96 1.83,65.09 2.49,70.14 3.59,75.11 5.12,79.97 7.07,84.68 9.43,89.20 12.16,93.49 15.27,97.54 18.70,101.30 22.46,104.73 26.51,107.84 30.80,110.57 35.32,112.93 40.03,114.88 44.89,116.41 49.86,117.51 54.91,118.17 60.04,118.40 160.00,118.40"/>
    </edge>
    <edge id="s_in" from="S" to="C" priority="1">
        <lane id="s_in_0" index="0" speed="13.89" length="189.60" shape="4.80,-200.00 4.80,-10.40"/>
        <lane id="s_in_1" index="1" speed="13.89" length="189.60" shape="1.60,-200.00 1.60,-10.40"/>
    </edge>
    <edge id="s_out" from="C" to="S" priority="1">
        <lane id="s_out_0" index="0" speed="13.89" length="189.60" shape="-4.80,-10.40 -4.80,-200.00"/>
        <lane id="s_out_1" index="1" speed="13.89" length="189.60" shape="-1.60,-10.40 -1.60,-200.00"/>
    </edge>
    <edge id="w_in" from="W" to="C" priority="1">
        <lane id="w_in_0" index="0" speed="13.89" length="189.60" shape="-200.00,-4.80 -10.40,-4.80"/>
        <lane id="w_in_1" index="1" speed="13.89" length="189.60" shape="-200.00,-1.60 -10.40,-1.60"/>
    </edge>
    <edge id="w_out" from="C" to="W" priority="1">
        <lane id="w_out_0" index="0" speed="13.89" length="189.60" shape="-10.40,4.80 -200.00,4.80"/>
        <lane id="w_out_1" index="1" speed="13.89" length="189.60" shape="-10.40,1.60 -200.00,1.60"/>
    </edge>

    <tlLogic id="C" type="static" programID="0" offset="0">
        <phase duration="15" state="rrrrrrrrrrrrGGGG"/>
        <phase duration="27" state="rrrrGGGgrrrrGGGg"/>
        <phase duration="3"  state="rrrryyyyrrrryyyy"/>
        <phase duration="42" state="GGGgrrrrGGGgrrrr"/>
        <phase duration="3"  state="yyyyrrrryyyyrrrr"/>
    </tlLogic>

    <junction id="C" type="traffic_light" x="0.00" y="0.00" incLanes="n_in_0 n_in_1 e_in_0 e_in_1 s_in_0 s_in_1 w_in_0 w_in_1" intLanes=":C_0_0 :C_1_0 :C_1_1 :C_16_0 :C_4_0 :C_5_0 :C_5_1 :C_17_0 :C_8_0 :C_9_0 :C_9_1 :C_18_0 :C_12_0 :C_13_0 :C_13_1 :C_19_0" shape="-6.40,10.40 6.40,10.40 6.84,8.18 7.40,7.40 8.18,6.84 9.18,6.51 10.40,6.40 10.40,-6.40 8.18,-6.84 7.40,-7.40 6.84,-8.18 6.51,-9.18 6.40,-10.40 -6.40,-10.40 -6.84,-8.18 -7.40,-7.40 -8.18,-6.84 -9.18,-6.51 -10.40,-6.40 -10.40,6.40 -8.18,6.84 -7.40,7.40 -6.84,8.18 -6.51,9.18">
        <request index="0"  response="0000000000000000" foes="0000000001100000" cont="0"/>
        <request index="1"  response="1000000010000000" foes="1111100011100000" cont="0"/>
        <request index="2"  response="1000000010000000" foes="1111100011100000" cont="0"/>
        <request index="3"  response="1000011010000000" foes="1110011011100000" cont="1"/>
        <request index="4"  response="0000011000000000" foes="0000011000000000" cont="0"/>
        <request index="5"  response="0000111000001111" foes="1000111000001111" cont="0"/>
        <request index="6"  response="0000111000001111" foes="1000111000001111" cont="0"/>
        <request index="7"  response="0110111000001110" foes="0110111000001110" cont="1"/>
        <request index="8"  response="0000000000000000" foes="0110000000000000" cont="0"/>
        <request index="9"  response="1000000010000000" foes="1110000011111000" cont="0"/>
        <request index="10" response="1000000010000000" foes="1110000011111000" cont="0"/>
        <request index="11" response="1000000010000110" foes="1110000011100110" cont="1"/>
        <request index="12" response="0000000000000110" foes="0000000000000110" cont="0"/>
        <request index="13" response="0000111100001110" foes="0000111110001110" cont="0"/>
        <request index="14" response="0000111100001110" foes="0000111110001110" cont="0"/>
        <request index="15" response="0000111001101110" foes="0000111001101110" cont="1"/>
    </junction>
    <junction id="E" type="dead_end" x="200.00" y="0.00" incLanes="e_out_0 e_out_1" intLanes="" shape="200.00,0.00 200.00,-6.40 200.00,0.00"/>
    <junction id="N" type="dead_end" x="160.00" y="120.00" incLanes="n_out_0 n_out_1" intLanes="" shape="160.00,120.00 160.00,113.60 160.00,120.00"/>
    <junction id="S" type="dead_end" x="0.00" y="-200.00" incLanes="s_out_0 s_out_1" intLanes="" shape="0.00,-200.00 -6.40,-200.00 0.00,-200.00"/>
    <junction id="W" type="dead_end" x="-200.00" y="0.00" incLanes="w_out_0 w_out_1" intLanes="" shape="-200.00,0.00 -200.00,6.40 -200.00,0.00"/>

    <junction id=":C_16_0" type="internal" x="-0.93" y="5.44" incLanes=":C_3_0 s_in_0 s_in_1" intLanes=":C_5_0 :C_5_1 :C_7_0 :C_8_0 :C_9_0 :C_9_1 :C_13_0 :C_13_1 :C_15_0"/>
    <junction id=":C_17_0" type="internal" x="5.44" y="0.93" incLanes=":C_7_0 w_in_0 w_in_1" intLanes=":C_1_0 :C_1_1 :C_3_0 :C_9_0 :C_9_1 :C_11_0 :C_12_0 :C_13_0 :C_13_1"/>
    <junction id=":C_18_0" type="internal" x="0.93" y="-5.44" incLanes=":C_11_0 n_in_0 n_in_1" intLanes=":C_0_0 :C_1_0 :C_1_1 :C_5_0 :C_5_1 :C_7_0 :C_13_0 :C_13_1 :C_15_0"/>
    <junction id=":C_19_0" type="internal" x="-5.44" y="-0.93" incLanes=":C_15_0 e_in_0 e_in_1" intLanes=":C_1_0 :C_1_1 :C_3_0 :C_4_0 :C_5_0 :C_5_1 :C_9_0 :C_9_1 :C_11_0"/>

    <connection from="e_in" to="n_out" fromLane="0" toLane="0" via=":C_4_0" tl="C" linkIndex="4" dir="r" state="o"/>
    <connection from="e_in" to="w_out" fromLane="0" toLane="0" via=":C_5_0" tl="C" linkIndex="5" dir="s" state="o"/>
    <connection from="e_in" to="w_out" fromLane="1" toLane="1" via=":C_5_1" tl="C" linkIndex="6" dir="s" state="o"/>
    <connection from="e_in" to="s_out" fromLane="1" toLane="1" via=":C_7_0" tl="C" linkIndex="7" dir="l" state="o"/>
    <connection from="n_in" to="w_out" fromLane="0" toLane="0" via=":C_0_0" tl="C" linkIndex="0" dir="r" state="O"/>
    <connection from="n_in" to="s_out" fromLane="0" toLane="0" via=":C_1_0" tl="C" linkIndex="1" dir="s" state="O"/>
    <connection from="n_in" to="s_out" fromLane="1" toLane="1" via=":C_1_1" tl="C" linkIndex="2" dir="s" state="O"/>
    <connection from="n_in" to="e_out" fromLane="1" toLane="1" via=":C_3_0" tl="C" linkIndex="3" dir="l" state="o"/>
    <connection from="s_in" to="e_out" fromLane="0" toLane="0" via=":C_8_0" tl="C" linkIndex="8" dir="r" state="O"/>
    <connection from="s_in" to="n_out" fromLane="0" toLane="0" via=":C_9_0" tl="C" linkIndex="9" dir="s" state="O"/>
    <connection from="s_in" to="n_out" fromLane="1" toLane="1" via=":C_9_1" tl="C" linkIndex="10" dir="s" state="O"/>
    <connection from="s_in" to="w_out" fromLane="1" toLane="1" via=":C_11_0" tl="C" linkIndex="11" dir="l" state="o"/>
    <connection from="w_in" to="s_out" fromLane="0" toLane="0" via=":C_12_0" tl="C" linkIndex="12" dir="r" state="o"/>
    <connection from="w_in" to="e_out" fromLane="0" toLane="0" via=":C_13_0" tl="C" linkIndex="13" dir="s" state="o"/>
    <connection from="w_in" to="e_out" fromLane="1" toLane="1" via=":C_13_1" tl="C" linkIndex="14" dir="s" state="o"/>
    <connection from="w_in" to="n_out" fromLane="1" toLane="1" via=":C_15_0" tl="C" linkIndex="15" dir="l" state="o"/>

    <connection from=":C_0" to="w_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_1" to="s_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_1" to="s_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_3" to="e_out" fromLane="0" toLane="1" via=":C_16_0" dir="l" state="m"/>
    <connection from=":C_16" to="e_out" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":C_4" to="n_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_5" to="w_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_5" to="w_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_7" to="s_out" fromLane="0" toLane="1" via=":C_17_0" dir="l" state="m"/>
    <connection from=":C_17" to="s_out" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":C_8" to="e_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_9" to="n_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_9" to="n_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_11" to="w_out" fromLane="0" toLane="1" via=":C_18_0" dir="l" state="m"/>
    <connection from=":C_18" to="w_out" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":C_12" to="s_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_13" to="e_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_13" to="e_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_15" to="n_out" fromLane="0" toLane="1" via=":C_19_0" dir="l" state="m"/>
    <connection from=":C_19" to="n_out" fromLane="0" toLane="1" dir="l" state="M"/>

</net>
