<?xml version="1.0" encoding="UTF-8"?>
<!-- The junction's signal program (given to netconvert as its tllogic file): a 90 s cycle as
     netconvert's static default, with the ego's west arm first and a leading protected left
     turn for it: 15 s of green for every movement of the west arm alone, then 27 s of green for
     the west-east axis (left turns yielding to the oncoming traffic), 3 s yellow, 42 s for the
     north-south axis, 3 s yellow. A default drive (18 s from t = 1 s) turns left in the
     protected phase; without it, the west arm's left-turn queue, the ego's lane, would wait
     for a gap in the oncoming stream that 50 veh/km never leaves. The state strings index the
     junction's 16 links as netconvert numbers them: n_in 0-3, e_in 4-7, s_in 8-11, w_in 12-15
     (each arm: right, straight, straight, left). -->
<tlLogics>
    <tlLogic id="C" type="static" programID="0" offset="0">
        <phase duration="15" state="rrrrrrrrrrrrGGGG"/>
        <phase duration="27" state="rrrrGGGgrrrrGGGg"/>
        <phase duration="3"  state="rrrryyyyrrrryyyy"/>
        <phase duration="42" state="GGGgrrrrGGGgrrrr"/>
        <phase duration="3"  state="yyyyrrrryyyyrrrr"/>
    </tlLogic>
</tlLogics>
