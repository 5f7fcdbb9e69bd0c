<?xml version="1.0" encoding="UTF-8"?>
<!-- Crossroads (issue 27): the west arm's connections (given for an edge, netconvert computes no
     others for it; the other arms' are its own). The ego's turn: from the west arm's left lane
     (1) onto the curving north arm's left lane. -->
<connections>
    <connection from="w_in" to="s_out" fromLane="0" toLane="0"/>
    <connection from="w_in" to="e_out" fromLane="0" toLane="0"/>
    <connection from="w_in" to="e_out" fromLane="1" toLane="1"/>
    <connection from="w_in" to="n_out" fromLane="1" toLane="1"/>
</connections>
