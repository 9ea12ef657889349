// A ring of `count` spheres around a central one, lit by a sun and a point light.
// Parameters (lumen render scenes/spheres.rhai -D count=12 -D radius=2.5 -o out.png):
//   count   spheres in the ring (default 8)
//   radius  radius of the ring (default 2.0)
// With --frames A..B the ring turns by 10 degrees per frame.

let n = if is_def_var("count") { count } else { 8 };
let ring = if is_def_var("radius") { radius } else { 2.0 };

camera(#{ eye: [0.0, 4.0, 7.0], look_at: [0.0, 0.3, 0.0], fov_y: 40.0, width: 320, height: 240 });
ambient([0.1, 0.1, 0.1]);

material("floor", #{ ambient: [1.0, 1.0, 1.0], diffuse: [0.7, 0.7, 0.7] });
material("centre", #{ ambient: [0.6, 0.6, 0.6], diffuse: [0.8, 0.8, 0.8], specular: [1.0, 1.0, 1.0], k_spec: 0.3 });

// One material per ring sphere: the hue goes round the colour wheel.
fn hue(i, n) {
    let a = 2.0 * PI() * i / n;
    [0.5 + 0.5 * cos(a), 0.5 + 0.5 * cos(a - 2.0944), 0.5 + 0.5 * cos(a + 2.0944)]
}

directional(#{ name: "sun", direction: [-1.0, -2.0, -1.0], color: [0.8, 0.8, 0.8] });
point(#{ name: "lamp", position: [0.0, 3.0, 0.0], color: [0.6, 0.6, 0.6], attenuation: [1.0, 0.0, 0.05] });

plane(#{ name: "floor", point: [0.0, 0.0, 0.0], normal: [0.0, 1.0, 0.0], material: "floor" });
sphere(#{ name: "centre", center: [0.0, 0.6, 0.0], radius: 0.6, material: "centre" });

let turn = frame * 10.0 * PI() / 180.0;
for i in 0..n {
    let c = hue(i, n);
    material(`ring${i}`, #{ ambient: c, diffuse: c });
    let a = 2.0 * PI() * i / n + turn;
    sphere(#{ name: `ring${i}`, center: [ring * cos(a), 0.3, ring * sin(a)], radius: 0.3, material: `ring${i}` });
}
