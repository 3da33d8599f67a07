//! Throwaway check of the 3D view with a hand-made scene: four leaders forming an inclined
//! rectangle drifting along the paper's helix (radius 2 m, rising 3 m in 60 s), followers with
//! trails and equilibrium rings, the hull, and an optional stress test with thousands of
//! followers. `cargo run --release --example view3d_demo [-- --spheres] [-- --planar]`.

#[cfg(not(feature = "app"))]
fn main() {
    eprintln!("view3d_demo needs the `app` feature");
}

#[cfg(feature = "app")]
fn main() -> eframe::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let demo = demo::Demo {
        spheres: args.iter().any(|a| a == "--spheres"),
        planar: args.iter().any(|a| a == "--planar"),
        extra_followers: args
            .iter()
            .position(|a| a == "--many")
            .and_then(|i| args.get(i + 1))
            .and_then(|n| n.parse().ok())
            .unwrap_or(0),
        frozen_time: args
            .iter()
            .position(|a| a == "--time")
            .and_then(|i| args.get(i + 1))
            .and_then(|n| n.parse().ok()),
        light: args.iter().any(|a| a == "--light"),
        ..Default::default()
    };
    let options = eframe::NativeOptions {
        depth_buffer: 24,
        viewport: egui::ViewportBuilder::default().with_inner_size([1280.0, 800.0]),
        ..Default::default()
    };
    eframe::run_native(
        "view3d_demo",
        options,
        Box::new(move |cc| {
            if let Some(rs) = cc.wgpu_render_state.as_ref() {
                containment::app::view3d::install(rs, 1);
            }
            if demo.light {
                cc.egui_ctx.set_theme(egui::Theme::Light);
            }
            Ok(Box::new(demo))
        }),
    )
}

#[cfg(feature = "app")]
mod demo {
    use std::f32::consts::TAU;

    use containment::app::scene::{BodyShape, FollowerDraw, Polyline, Scene3d};
    use containment::app::view3d::View3d;

    #[derive(Default)]
    pub struct Demo {
        pub spheres: bool,
        pub planar: bool,
        pub extra_followers: usize,
        pub frozen_time: Option<f32>,
        pub light: bool,
        pub view: View3d,
        pub fps: f32,
        pub view_ms: f32,
    }

    const LEADER_COLOR: [f32; 4] = [0.9, 0.55, 0.05, 1.0];
    const FOLLOWER_COLORS: [[f32; 4]; 5] = [
        [0.1, 0.35, 0.9, 1.0],
        [0.05, 0.6, 0.2, 1.0],
        [0.75, 0.1, 0.6, 1.0],
        [0.0, 0.55, 0.65, 1.0],
        [0.7, 0.1, 0.1, 1.0],
    ];

    /// Helix centre of the leaders at time t [s].
    fn centre(t: f32) -> [f32; 3] {
        let w = TAU / 60.0;
        [2.0 * (w * t).cos(), 2.0 * (w * t).sin(), 3.0 * t / 60.0]
    }

    /// Leaders: an inclined 2 m × 1.2 m rectangle around the helix centre.
    fn leader_positions(t: f32, planar: bool) -> Vec<[f32; 3]> {
        let c = centre(t);
        [(-1.0, -0.6), (1.0, -0.6), (1.0, 0.6), (-1.0, 0.6)]
            .iter()
            .map(|&(x, y)| {
                let z = if planar { 0.0 } else { c[2] + 0.5 * x };
                [c[0] + x, c[1] + y, z]
            })
            .collect()
    }

    /// Follower i at time t: spiralling in towards a point inside the hull.
    fn follower(i: usize, t: f32, planar: bool) -> ([f32; 3], [f32; 3]) {
        let c = centre(t);
        let phase = i as f32 * 1.3;
        let decay = 1.0 + 2.5 * (-t / 15.0).exp();
        let (ox, oy) = (
            0.6 * (0.4 * t + phase).cos() * decay,
            0.4 * (0.4 * t + phase).sin() * decay,
        );
        let oz = if planar {
            0.0
        } else {
            0.5 * ox + 0.3 * (0.5 * t + phase).sin() * decay
        };
        let p = [c[0] + ox, c[1] + oy, if planar { 0.0 } else { c[2] + oz }];
        // Equilibrium: a fixed convex combination of the leaders.
        let l = leader_positions(t, planar);
        let wts = [
            0.1 + 0.15 * i as f32 / 5.0,
            0.3,
            0.35 - 0.15 * i as f32 / 5.0,
            0.25,
        ];
        let mut q = [0.0; 3];
        for (w, p) in wts.iter().zip(&l) {
            for k in 0..3 {
                q[k] += w * p[k];
            }
        }
        (p, q)
    }

    impl Demo {
        fn scene(&self, t: f32) -> Scene3d {
            let planar = self.planar;
            let leaders = leader_positions(t, planar);
            let leader_trails = (0..4)
                .map(|k| {
                    (0..60)
                        .map(|j| leader_positions(t - 8.0 + j as f32 * 8.0 / 59.0, planar)[k])
                        .collect()
                })
                .collect();
            let shape = if self.spheres || planar {
                BodyShape::Sphere
            } else {
                BodyShape::Vehicle { length: 0.45 }
            };
            let mut followers: Vec<FollowerDraw> = (0..5)
                .map(|i| {
                    let (p, q) = follower(i, t, planar);
                    let (p_next, _) = follower(i, t + 0.05, planar);
                    let v = [p_next[0] - p[0], p_next[1] - p[1], p_next[2] - p[2]];
                    let yaw = v[1].atan2(v[0]);
                    let pitch = -(v[2]).atan2((v[0] * v[0] + v[1] * v[1]).sqrt());
                    let roll = 0.6 * (0.7 * t + i as f32).sin();
                    FollowerDraw {
                        position: p,
                        rpy: if planar { [0.0; 3] } else { [roll, pitch, yaw] },
                        shape,
                        color: FOLLOWER_COLORS[i],
                        trail: (0..80)
                            .map(|j| follower(i, t - 10.0 + j as f32 * 10.0 / 79.0, planar).0)
                            .collect(),
                        equilibrium: q,
                        ring: true,
                    }
                })
                .collect();
            for n in 0..self.extra_followers {
                let (a, b) = ((n as f32 * 0.618).fract(), (n as f32 * 0.381).fract());
                let c = centre(t);
                followers.push(FollowerDraw {
                    position: [
                        c[0] + 3.0 * (a - 0.5),
                        c[1] + 3.0 * (b - 0.5),
                        c[2] + (a * 7.0).fract() - 0.5,
                    ],
                    rpy: [0.0, 0.0, TAU * a],
                    shape,
                    color: FOLLOWER_COLORS[n % 5],
                    trail: Vec::new(),
                    equilibrium: c,
                    ring: true,
                });
            }
            let vertices = leaders.clone();
            let arm = Polyline {
                points: vec![[0.0, 0.0, 0.0], [0.8, 0.6, 0.0], [1.3, 1.4, 0.0]],
                color: [0.2, 0.2, 0.2, 1.0],
                width_px: 5.0,
            };
            Scene3d {
                leaders,
                leader_colors: vec![LEADER_COLOR; 4],
                leader_trails,
                hull_vertices: vertices,
                hull_triangles: vec![[0, 1, 2], [0, 2, 3]],
                hull_edges: vec![[0, 1], [1, 2], [2, 3], [3, 0]],
                followers,
                polylines: if planar { vec![arm] } else { Vec::new() },
                planar,
                axis_labels: if planar {
                    ["q1 [rad]".into(), "q2 [rad]".into(), String::new()]
                } else {
                    ["x [m]".into(), "y [m]".into(), "z [m]".into()]
                },
            }
        }
    }

    impl eframe::App for Demo {
        fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
            let t = self
                .frozen_time
                .unwrap_or_else(|| ui.input(|i| i.time) as f32 + 20.0);
            let dt = ui.input(|i| i.stable_dt).max(1e-4);
            self.fps = 0.95 * self.fps + 0.05 / dt;
            let scene = self.scene(t);
            egui::Panel::top("demo_top").show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.label(format!(
                        "t = {t:.1} s · {:.0} fps · View3d::ui {:.2} ms",
                        self.fps, self.view_ms
                    ));
                    ui.checkbox(&mut self.spheres, "spheres");
                    ui.checkbox(&mut self.planar, "planar");
                    ui.add(
                        egui::Slider::new(&mut self.extra_followers, 0..=10_000)
                            .text("extra followers"),
                    );
                });
            });
            egui::CentralPanel::default_margins().show(ui, |ui| {
                let start = std::time::Instant::now();
                if std::env::var_os("VIEW3D_DEMO_SKIP").is_some() {
                    ui.label("view skipped (VIEW3D_DEMO_SKIP)");
                } else {
                    self.view.ui(ui, &scene);
                }
                let ms = start.elapsed().as_secs_f32() * 1e3;
                self.view_ms = 0.9 * self.view_ms + 0.1 * ms;
            });
            if self.frozen_time.is_none() {
                ui.ctx().request_repaint();
            }
        }
    }
}
