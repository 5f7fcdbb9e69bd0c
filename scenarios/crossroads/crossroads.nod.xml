<?xml version="1.0" encoding="UTF-8"?>
<!-- Crossroads (issue 27): a four-arm junction with traffic lights at the origin; the west, east
     and south arms are straight (200 m), the north arm curves onto east and ends at N.
     Source of crossroads.net.xml (make_net.sh). -->
<nodes>
    <node id="C" x="0.00" y="0.00" type="traffic_light"/>
    <node id="W" x="-200.00" y="0.00" type="priority"/>
    <node id="E" x="200.00" y="0.00" type="priority"/>
    <node id="S" x="0.00" y="-200.00" type="priority"/>
    <node id="N" x="160.00" y="120.00" type="priority"/>
</nodes>
