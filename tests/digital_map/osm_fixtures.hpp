#pragma once

// Hand-written OSM files for the digital map's tests, laid out around (43.73, 7.42).

namespace navgraph::digital_map::testdata {

// A square building (way 10, its first node repeated), a courtyard block (relation 20: an
// outer ring of ways 21+22 and an inner way 23), a street (way 30) through a node the
// extract lacks (399) and a repeated node, a tagged node, an untagged way.
constexpr const char* kBlock = R"(<?xml version="1.0" encoding="UTF-8"?>
<osm version="0.6" generator="test">
  <bounds minlat="43.7290" minlon="7.4190" maxlat="43.7310" maxlon="7.4210"/>
  <node id="1" version="1" lat="43.7300" lon="7.4200"/>
  <node id="2" version="1" lat="43.7300" lon="7.4201"/>
  <node id="3" version="1" lat="43.7301" lon="7.4201"/>
  <node id="4" version="1" lat="43.7301" lon="7.4200"/>
  <node id="11" version="1" lat="43.7302" lon="7.4200"/>
  <node id="12" version="1" lat="43.7302" lon="7.4204"/>
  <node id="13" version="1" lat="43.7306" lon="7.4204"/>
  <node id="14" version="1" lat="43.7306" lon="7.4200"/>
  <node id="15" version="1" lat="43.7303" lon="7.4201"/>
  <node id="16" version="1" lat="43.7303" lon="7.4203"/>
  <node id="17" version="1" lat="43.7305" lon="7.4203"/>
  <node id="18" version="1" lat="43.7305" lon="7.4201"/>
  <node id="31" version="1" lat="43.7298" lon="7.4195"/>
  <node id="32" version="1" lat="43.7298" lon="7.4205"/>
  <node id="33" version="1" lat="43.7308" lon="7.4205"/>
  <node id="40" version="1" lat="43.7299" lon="7.4199">
    <tag k="highway" v="street_lamp"/>
  </node>
  <way id="10" version="1">
    <nd ref="1"/><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="1"/>
    <tag k="building" v="yes"/>
    <tag k="height" v="12"/>
  </way>
  <way id="21" version="1"><nd ref="11"/><nd ref="12"/><nd ref="13"/></way>
  <way id="22" version="1"><nd ref="13"/><nd ref="14"/><nd ref="11"/></way>
  <way id="23" version="1"><nd ref="15"/><nd ref="16"/><nd ref="17"/><nd ref="18"/><nd ref="15"/></way>
  <way id="30" version="1">
    <nd ref="31"/><nd ref="399"/><nd ref="32"/><nd ref="32"/><nd ref="33"/>
    <tag k="highway" v="residential"/>
    <tag k="name" v="Rue du Test"/>
  </way>
  <relation id="20" version="1">
    <member type="way" ref="21" role="outer"/>
    <member type="way" ref="22" role="outer"/>
    <member type="way" ref="23" role="inner"/>
    <tag k="type" v="multipolygon"/>
    <tag k="building" v="apartments"/>
  </relation>
</osm>
)";

}  // namespace navgraph::digital_map::testdata
