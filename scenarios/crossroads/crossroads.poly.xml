<?xml version="1.0" encoding="UTF-8"?>
<!-- Buildings of the crossroads (issue 27), as a SUMO additional file (sumo-gui draws them).
     Footprints in the net's frame (the junction at the origin), metres; height above ground
     and an ITU-R P.2040 material, as in scenarios/urban_canyon/canyon.poly.xml. Eight blocks
     set back 12 m or more from the lane centres; inside the curve a glass tower, kept clear of
     the BS's lines of sight to the north arm and the curve. -->
<additional xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/additional_file.xsd">
    <poly id="sw_0" type="building" color="190,180,165" fill="1" layer="1" shape="-95.00,-60.00 -42.00,-60.00 -42.00,-14.00 -95.00,-14.00">
        <param key="height" value="25.0"/>
        <param key="material" value="concrete"/>
    </poly>
    <poly id="sw_1" type="building" color="140,180,210" fill="1" layer="1" shape="-36.00,-52.00 -14.00,-52.00 -14.00,-14.00 -36.00,-14.00">
        <param key="height" value="35.0"/>
        <param key="material" value="glass"/>
    </poly>
    <poly id="nw_0" type="building" color="190,180,165" fill="1" layer="1" shape="-100.00,14.00 -46.00,14.00 -46.00,52.00 -100.00,52.00">
        <param key="height" value="18.0"/>
        <param key="material" value="concrete"/>
    </poly>
    <poly id="nw_1" type="building" color="140,180,210" fill="1" layer="1" shape="-40.00,14.00 -14.00,14.00 -14.00,44.00 -40.00,44.00">
        <param key="height" value="30.0"/>
        <param key="material" value="glass"/>
    </poly>
    <poly id="se_0" type="building" color="190,180,165" fill="1" layer="1" shape="14.00,-62.00 72.00,-62.00 72.00,-14.00 14.00,-14.00">
        <param key="height" value="22.0"/>
        <param key="material" value="concrete"/>
    </poly>
    <poly id="ne_0" type="building" color="140,180,210" fill="1" layer="1" shape="30.00,14.00 54.00,14.00 54.00,34.00 30.00,34.00">
        <param key="height" value="40.0"/>
        <param key="material" value="glass"/>
    </poly>
    <poly id="n_0" type="building" color="190,180,165" fill="1" layer="1" shape="-52.00,64.00 -14.00,64.00 -14.00,112.00 -52.00,112.00">
        <param key="height" value="20.0"/>
        <param key="material" value="concrete"/>
    </poly>
    <poly id="n_1" type="building" color="190,180,165" fill="1" layer="1" shape="20.00,134.00 92.00,134.00 92.00,168.00 20.00,168.00">
        <param key="height" value="28.0"/>
        <param key="material" value="concrete"/>
    </poly>
</additional>
