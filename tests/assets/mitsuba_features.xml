<?xml version="1.0"?>
<!-- Every Mitsuba plugin liar-gpu imports, once (tests/suite/mitsuba_import.rs). -->
<scene version="3.0.0">
    <default name="glass_ior" value="bk7"/>
    <integrator type="path">
        <integer name="max_depth" value="-1"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world">
            <lookat origin="0, 1, 6" target="0, 0.5, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="4"/>
            <integer name="seed" value="3"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="40"/>
            <integer name="height" value="20"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <bsdf type="twosided" id="floor">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.4 0.5 0.6"/>
        </bsdf>
    </bsdf>
    <bsdf type="dielectric" id="glass">
        <string name="int_ior" value="$glass_ior"/>
        <string name="ext_ior" value="air"/>
    </bsdf>
    <bsdf type="thindielectric" id="pane">
        <float name="int_ior" value="1.5"/>
    </bsdf>
    <bsdf type="roughconductor" id="gold">
        <string name="material" value="Au"/>
        <string name="distribution" value="ggx"/>
        <float name="alpha" value="0.2"/>
    </bsdf>
    <bsdf type="conductor" id="chrome"/>
    <bsdf type="roughplastic" id="plastic">
        <rgb name="diffuse_reflectance" value="0.8, 0.1, 0.1"/>
        <string name="distribution" value="ggx"/>
        <float name="alpha" value="0.3"/>
    </bsdf>
    <bsdf type="plastic" id="shiny">
        <spectrum name="diffuse_reflectance" value="0.25"/>
    </bsdf>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="5"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <ref id="floor"/>
    </shape>
    <shape type="sphere">
        <point name="center" x="-1.5" y="0.5" z="0"/>
        <float name="radius" value="0.5"/>
        <ref id="glass"/>
    </shape>
    <shape type="disk">
        <transform name="to_world">
            <scale value="0.4"/>
            <translate x="1.5" y="0.5"/>
        </transform>
        <ref id="pane"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="../../scenes/meshes/pebble.ply"/>
        <transform name="to_world">
            <translate y="0.2"/>
        </transform>
        <ref id="gold"/>
    </shape>
    <shape type="shapegroup" id="block">
        <shape type="cube">
            <transform name="to_world">
                <scale value="0.2"/>
            </transform>
            <ref id="plastic"/>
        </shape>
    </shape>
    <shape type="instance">
        <ref id="block"/>
        <transform name="to_world">
            <translate x="-0.6" y="0.2" z="1"/>
        </transform>
    </shape>
    <shape type="instance">
        <ref id="block"/>
        <transform name="to_world">
            <rotate y="1" angle="30"/>
            <translate x="0.6" y="0.2" z="1"/>
        </transform>
    </shape>
    <shape type="sphere">
        <point name="center" value="0, 1.6, 0"/>
        <float name="radius" value="0.3"/>
        <ref id="chrome"/>
    </shape>
    <shape type="cube">
        <transform name="to_world">
            <scale value="0.2"/>
            <translate x="0" y="0.2" z="2"/>
        </transform>
        <ref id="shiny"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.3"/>
            <rotate x="1" angle="90"/>
            <translate y="3"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="10, 9, 8"/>
        </emitter>
    </shape>
    <emitter type="point">
        <point name="position" value="2, 3, 2"/>
        <rgb name="intensity" value="5"/>
    </emitter>
    <emitter type="spot">
        <transform name="to_world">
            <lookat origin="-2, 3, 2" target="0, 0, 0"/>
        </transform>
        <float name="cutoff_angle" value="25"/>
        <float name="beam_width" value="25"/>
        <rgb name="intensity" value="20"/>
    </emitter>
    <emitter type="directional">
        <vector name="direction" value="0, -1, -1"/>
        <rgb name="irradiance" value="0.5"/>
    </emitter>
    <emitter type="envmap">
        <string name="filename" value="../../scenes/maps/spruit_sunrise_1k.hdr"/>
        <transform name="to_world">
            <rotate y="1" angle="185"/>
        </transform>
        <float name="scale" value="0.5"/>
    </emitter>
</scene>
