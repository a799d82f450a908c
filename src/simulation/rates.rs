//! The right-hand side of every particle: each material particle's rates from its own model
//! ([`crate::materials::MaterialModel::rates`]), each rigid-body particle's acceleration from
//! the material around it ([`crate::boundaries::body_force`]); wall particles have none.

use crate::boundaries::body_force::boundary_acceleration;
use crate::dynamics::{PairInputs, ParticleRates, RatesContext, Terms};
use crate::materials::Material;
use crate::neighbour::{CLUSTER, NeighbourList};
use crate::particles::{Kind, Particles, Rates};
use rayon::prelude::*;

/// Fills `rates` for every material particle that is awake from the current state (wall values
/// must already be extrapolated and `inputs` updated), and the acceleration of every rigid-body
/// particle from the material; entries of other particles (walls, sleeping material) are
/// zeroed. With [`Terms::Momentum`] or [`Terms::Kinematics`] only those rates are written.
pub fn material_rates<const D: usize>(
    particles: &Particles<D>,
    materials: &[Material],
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
    rates: &mut Rates<D>,
    terms: Terms,
) {
    match terms {
        Terms::All => {
            rates_pass::<D, true, true>(particles, materials, inputs, neighbours, ctx, rates)
        }
        Terms::Momentum => {
            rates_pass::<D, true, false>(particles, materials, inputs, neighbours, ctx, rates)
        }
        Terms::Kinematics => {
            rates_pass::<D, false, true>(particles, materials, inputs, neighbours, ctx, rates)
        }
    }
}

/// The neighbour pass, compiled once per combination of terms. It takes the particles a
/// cluster of [`CLUSTER`] at a time: where the list keeps the union of a cluster's rows
/// ([`NeighbourList::cluster_row`]) and at least half the cluster are awake particles of one
/// material with a pair loop over such a union ([`Material::cluster_rates`]), those take its
/// rates; every other particle takes its own row.
fn rates_pass<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    particles: &Particles<D>,
    materials: &[Material],
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
    rates: &mut Rates<D>,
) {
    (
        rates.x.par_chunks_mut(CLUSTER),
        rates.v.par_chunks_mut(CLUSTER),
        rates.rho.par_chunks_mut(CLUSTER),
        rates.sigma.par_chunks_mut(CLUSTER),
        rates.eps_eq.par_chunks_mut(CLUSTER),
        rates.eps_p.par_chunks_mut(CLUSTER),
        rates.rho_diffusion.par_chunks_mut(CLUSTER),
        rates.approach.par_chunks_mut(CLUSTER),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(crate::parallel::NEIGHBOUR_CHUNK / CLUSTER)
        .for_each(
            |(c, (dx, dv, drho, dsigma, deps, deps_p, drho_diffusion, approach))| {
                let first = c * CLUSTER;
                let together = cluster_rates::<D, MOMENTUM, KINEMATICS>(
                    first, particles, materials, inputs, neighbours, ctx,
                );
                for l in 0..dx.len() {
                    let r = match &together {
                        Some((rates, taken)) if taken[l] => rates[l],
                        _ => particle_rates::<D, MOMENTUM, KINEMATICS>(
                            first + l,
                            particles,
                            materials,
                            inputs,
                            neighbours,
                            ctx,
                        ),
                    };
                    if MOMENTUM {
                        dv[l] = r.v;
                        approach[l] = r.approach;
                    }
                    if KINEMATICS {
                        dx[l] = r.x;
                        drho[l] = r.rho;
                        dsigma[l] = r.sigma;
                        deps[l] = r.eps_eq;
                        deps_p[l] = r.eps_p;
                        drho_diffusion[l] = r.rho_diffusion;
                    }
                }
            },
        );
}

/// The rates of the particles of cluster `first..first + CLUSTER` from a model's pair loop over
/// the union of the cluster's rows, and which of them it gives (`true` for each particle that
/// takes them): the awake particles of the material of the cluster's first awake particle,
/// where they are at least half the cluster, the list keeps its union, and the model has such
/// a loop. The loop computes every lane; the others (walls, bodies, sleeping or other
/// material) are left to their own rows.
#[inline(always)]
fn cluster_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    first: usize,
    particles: &Particles<D>,
    materials: &[Material],
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
) -> Option<([ParticleRates<D>; CLUSTER], [bool; CLUSTER])> {
    let union = neighbours.cluster_row(first / CLUSTER)?;
    let lead = (first..first + CLUSTER).find(|&i| particles.integrated(i))?;
    let material = particles.material[lead];
    let taken: [bool; CLUSTER] = std::array::from_fn(|l| {
        particles.integrated(first + l) && particles.material[first + l] == material
    });
    if taken.iter().filter(|&&t| t).count() * 2 < CLUSTER {
        return None;
    }
    let rates = materials[material as usize]
        .cluster_rates::<D, MOMENTUM, KINEMATICS>(first, union, particles, inputs, ctx)?;
    Some((rates, taken))
}

/// The rates of particle `i` from its own row: a material particle's from its model, a rigid
/// particle's acceleration from the material around it, zero for the others.
#[inline(always)]
fn particle_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    i: usize,
    particles: &Particles<D>,
    materials: &[Material],
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
) -> ParticleRates<D> {
    if particles.integrated(i) {
        materials[particles.material[i] as usize]
            .rates::<D, MOMENTUM, KINEMATICS>(i, particles, inputs, neighbours, ctx)
    } else if particles.kind[i] == Kind::Rigid && MOMENTUM {
        let mut r = ParticleRates::zero();
        r.v = boundary_acceleration(i, particles, materials, inputs, neighbours, ctx);
        r
    } else {
        ParticleRates::zero()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Terms;
    use crate::math::Vector;
    use crate::scenes::{build, parse_scene};

    /// The pass with the clusters' loops gives every particle the rates of the pass that takes
    /// each particle's own row, to rounding: on a scene in motion after `steps` steps, with
    /// walls in some clusters and a third of the material asleep; at least `least_mixed`
    /// clusters of mixed particles take the clusters' loop.
    fn clusters_give_the_rates_of_the_rows<const D: usize>(
        text: &str,
        overrides: &[&str],
        steps: usize,
        least_mixed: usize,
    ) {
        let overrides: Vec<String> = overrides.iter().map(|o| o.to_string()).collect();
        let mut sim = build::<D>(&parse_scene(text, &overrides).unwrap()).simulation;
        for _ in 0..steps {
            sim.step().unwrap();
        }
        for i in (0..sim.particles.len()).step_by(3) {
            sim.particles.asleep[i] = sim.particles.kind[i].is_material();
        }
        let _ = sim.rates_now().unwrap();
        let ctx = RatesContext {
            kernel: &sim.physics.kernel,
            gravity: sim.physics.gravity,
            artificial_viscosity: sim.physics.artificial_viscosity,
            damping: None,
            xsph_epsilon: sim.physics.xsph,
            density_diffusion: sim.physics.density_diffusion,
        };
        let rows = sim.neighbours.clone().with_clusters(false);
        let n = sim.particles.len();
        let evaluate = |list: &NeighbourList<D>| {
            let mut rates = Rates::zeros(n);
            let (p, m, inputs) = (&sim.particles, &sim.physics.materials, &sim.pair_inputs);
            material_rates(p, m, inputs, list, &ctx, &mut rates, Terms::All);
            rates
        };
        let (together, alone) = (evaluate(&sim.neighbours), evaluate(&rows));
        let mixed = (0..n / CLUSTER)
            .filter(|&c| {
                let integrated = (c * CLUSTER..(c + 1) * CLUSTER)
                    .filter(|&i| sim.particles.integrated(i))
                    .count();
                sim.neighbours.cluster_row(c).is_some() && integrated < CLUSTER
            })
            .count();
        assert!(mixed >= least_mixed, "{mixed} clusters of mixed particles");
        let near = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-11 * scale.max(1e-300);
        for i in 0..n {
            let (a, b) = (&together, &alone);
            assert!(
                (a.v[i] - b.v[i]).norm() <= 1e-11 * b.v[i].norm().max(10.0),
                "{i}"
            );
            assert!(
                (a.x[i] - b.x[i]).norm() <= 1e-11 * b.x[i].norm().max(1.0),
                "{i}"
            );
            assert!(near(a.rho[i], b.rho[i], b.rho[i].abs().max(1.0)), "{i}");
            assert!((a.sigma[i] - b.sigma[i]).norm() <= 1e-11 * b.sigma[i].norm().max(1e3));
            assert!(near(a.approach[i], b.approach[i], b.approach[i]), "{i}");
            if !sim.particles.integrated(i) && sim.particles.kind[i] != Kind::Rigid {
                assert_eq!(a.v[i], Vector::<D>::zeros(), "{i}");
            }
        }
    }

    #[test]
    fn clusters_give_the_rates_of_the_rows_in_the_2d_column() {
        let text = include_str!("../../scenes/column_collapse.toml");
        clusters_give_the_rates_of_the_rows::<2>(text, &["simulation.spacing=0.005"], 300, 50);
    }

    #[test]
    fn clusters_give_the_rates_of_the_rows_in_the_3d_column() {
        let text = include_str!("../../scenes/column_collapse_3d.toml");
        clusters_give_the_rates_of_the_rows::<3>(text, &[], 300, 40);
    }

    #[test]
    fn clusters_give_the_rates_of_the_rows_in_the_3d_dam_break() {
        let text = include_str!("../../scenes/dambreak_3d.toml");
        clusters_give_the_rates_of_the_rows::<3>(text, &[], 100, 40);
    }

    /// The static walls of a cluster extrapolated in lanes over the union of the cluster's rows
    /// take the values the walls' own rows give them, to rounding: on a scene in motion after
    /// `steps` steps, where at least `least` clusters of walls take the lanes.
    fn walls_in_lanes_take_the_values_of_their_rows<const D: usize>(
        text: &str,
        steps: usize,
        least: usize,
    ) {
        use crate::boundaries::extrapolation::{LANE_PAIR_COST, WallBuffer, extrapolate_walls};
        let mut sim = build::<D>(&parse_scene(text, &[]).unwrap()).simulation;
        for _ in 0..steps {
            sim.step().unwrap();
        }
        let _ = sim.rates_now().unwrap();
        let physics = &sim.physics;
        let setting = physics.wall_setting();
        let p = &sim.particles;
        let in_lanes = (0..p.len() / CLUSTER)
            .filter(|&c| {
                let members = c * CLUSTER..(c + 1) * CLUSTER;
                let pairs: usize = members.clone().map(|w| sim.neighbours.row(w).len()).sum();
                members.clone().all(|w| p.kind[w] == Kind::Wall)
                    && sim.neighbours.cluster_row(c).is_some_and(|union| {
                        let material = union.iter().filter(|&&f| p.kind[f as usize].is_material());
                        pairs > 0 && material.count() as f64 * LANE_PAIR_COST <= pairs as f64
                    })
            })
            .count();
        assert!(in_lanes >= least, "{in_lanes} clusters of walls in lanes");
        let extrapolated = |list: &NeighbourList<D>| {
            let mut p = sim.particles.clone();
            let walls = &sim.boundary_indices;
            let (kernel, gradients) = (&physics.kernel, &sim.stress_gradients);
            let mut buffer = WallBuffer::default();
            extrapolate_walls(
                &mut p,
                walls,
                list,
                kernel,
                &setting,
                gradients,
                &mut buffer,
                |_, _| None,
            );
            p
        };
        let rows = sim.neighbours.clone().with_clusters(false);
        let (together, alone) = (extrapolated(&sim.neighbours), extrapolated(&rows));
        for &w in &sim.boundary_indices {
            let (a, b) = (&together.state, &alone.state);
            let w = w as usize;
            assert!(
                (a.v[w] - b.v[w]).norm() <= 1e-12 * b.v[w].norm().max(1.0),
                "{w}"
            );
            let scale = b.sigma[w].norm().max(1.0);
            assert!((a.sigma[w] - b.sigma[w]).norm() <= 1e-12 * scale, "{w}");
            assert!((a.rho[w] - b.rho[w]).abs() <= 1e-12 * b.rho[w], "{w}");
        }
    }

    #[test]
    fn walls_in_lanes_take_the_values_of_their_rows_in_the_3d_column() {
        let text = include_str!("../../scenes/column_collapse_3d.toml");
        walls_in_lanes_take_the_values_of_their_rows::<3>(text, 300, 100);
    }

    #[test]
    fn walls_in_lanes_take_the_values_of_their_rows_in_the_3d_dam_break() {
        let text = include_str!("../../scenes/dambreak_3d.toml");
        walls_in_lanes_take_the_values_of_their_rows::<3>(text, 100, 100);
    }

    #[test]
    fn walls_in_lanes_take_the_values_of_their_rows_in_the_2d_dam_break() {
        let text = include_str!("../../scenes/dambreak.toml");
        walls_in_lanes_take_the_values_of_their_rows::<2>(text, 300, 5);
    }

    /// The pair inputs that a step keeps (those of sleeping soil and of boundary particles with
    /// no listed neighbour) are, wherever a pair loop reads them, the inputs computed afresh:
    /// on the wheel with sleeping soil, soon after the bed fell asleep.
    #[test]
    fn kept_pair_inputs_are_those_computed_afresh() {
        let text = include_str!("../../scenes/wheel.toml");
        let overrides: Vec<String> = [
            "simulation.spacing=0.008",
            "sleep.enabled=true",
            "sleep.speed=0.003",
            "sleep.body_zone=1",
            "simulation.reorder_every=100000",
        ]
        .iter()
        .map(|o| o.to_string())
        .collect();
        let mut sim = build::<2>(&parse_scene(text, &overrides).unwrap()).simulation;
        // Past the settling time, with no reordering of the particles (which would make every
        // input be computed afresh) since the bed fell asleep.
        while sim.time < 0.03 {
            sim.step().unwrap();
        }
        let _ = sim.rates_now().unwrap();
        let p = &sim.particles;
        let mut fresh = PairInputs::default();
        fresh.update(p);
        let read = |i: usize| p.kind[i].is_material() || sim.neighbours.has_neighbours(i);
        let asleep = (0..p.len()).filter(|&i| p.asleep[i]).count();
        let unread = (0..p.len()).filter(|&i| !read(i)).count();
        assert!(
            asleep > 100 && unread > 100,
            "{asleep} asleep, {unread} unread"
        );
        for i in (0..p.len()).filter(|&i| read(i)) {
            let (a, b) = (&sim.pair_inputs.packed[i], &fresh.packed[i]);
            assert!(
                a.x == b.x && a.v == b.v && a.rho == b.rho && a.mass == b.mass,
                "{i}: state"
            );
            assert!(
                a.volume == b.volume && a.pressure_over_rho2 == b.pressure_over_rho2,
                "{i}: volume, pressure"
            );
            assert_eq!(
                sim.pair_inputs.stress_over_rho2[i], fresh.stress_over_rho2[i],
                "{i}: stress"
            );
        }
    }
}
