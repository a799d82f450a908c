//! The material models, each a self-contained system in its own folder: its parameters, the
//! rates of one of its particles (the discrete equations over its neighbours), its projection
//! onto the admissible set after each update (return mapping, equation of state), its
//! stabilisation, what it contributes to the time-step limit, its side of the coupling with
//! rigid bodies, and its device table and shaders:
//!
//! - [`soil`]: elastic-perfectly-plastic Drucker-Prager soil (Bui et al. 2008);
//! - [`water`]: weakly compressible water with the Tait equation of state (Monaghan 1994).
//!
//! The passes reach a model only through [`MaterialModel`], on the [`Material`] of a particle.
//! A new model is a new folder implementing the trait and one line in the list below.

#[cfg(test)]
mod elastic;
pub mod invariants;
pub mod soil;
pub mod water;

pub use soil::{DruckerPrager, SoilRow};
pub use water::{Water, WaterRow};

use crate::dynamics::{BoundarySums, PairInputs, ParticleRates, RatesContext};
use crate::math::{Tensor, Vector};
use crate::neighbour::{CLUSTER, NeighbourList};
use crate::particles::{Kind, Particles};
use crate::shader_types::{ShaderStruct, loader};

/// One pair of a boundary particle `b` (of a rigid body) and a material particle `f`, as the
/// momentum equation at `b` sees it ([`MaterialModel::add_reaction`]).
#[derive(Clone, Copy, Debug)]
pub struct BoundaryPair<const D: usize> {
    /// The material particle.
    pub f: usize,
    /// Its mass, kg.
    pub m_f: f64,
    /// `grad_b W_bf`.
    pub grad_w: Vector<D>,
    /// `(dW/dr)/r` at `r_bf`.
    pub factor: f64,
    /// `|r_bf|^2`.
    pub r2: f64,
    /// The regularised `1/(r^2 + 0.01 h^2)`.
    pub inv_r2: f64,
    /// The approach rate `mu_bf` of the artificial viscosity.
    pub approach: f64,
    /// `2/(rho_b + rho_f)`.
    pub inv_rho_bf: f64,
    /// `1/rho_b`.
    pub inv_rho_b: f64,
    /// `v_b - v_f`.
    pub v_bf: Vector<D>,
}

/// What the passes ask of a material model. Every method is of one particle (or one pair), so
/// that the passes that call it run in parallel over the particles.
pub trait MaterialModel {
    /// The model's name, as scenes spell it.
    fn name(&self) -> &'static str;

    /// The particle kind of the model's particles (how the output names them, and which
    /// neighbours share their XSPH and stress filter).
    fn kind(&self) -> Kind;

    /// Rest density, kg/m^3.
    fn density(&self) -> f64;

    /// The fastest signal speed at rest, m/s: the speed of the CFL condition.
    fn wave_speed(&self) -> f64;

    /// Kinematic viscosity, m^2/s, for the viscous time-step condition (0 if none).
    fn viscosity(&self) -> f64 {
        0.0
    }

    /// The rate `mu`, 1/s, of the viscous damping `-mu v` for a damping coefficient `xi`
    /// (Nguyen et al. 2017) and smoothing length `h` (0: the model is not damped).
    fn damping_rate(&self, _xi: f64, _h: f64) -> f64 {
        0.0
    }

    /// The rates of particle `i` (a particle of this model) from one pass over its neighbours;
    /// only the momentum or kinematic parts when the other flag is off.
    fn rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
        &self,
        i: usize,
        particles: &Particles<D>,
        inputs: &PairInputs<D>,
        neighbours: &NeighbourList<D>,
        ctx: &RatesContext<'_, D>,
    ) -> ParticleRates<D>;

    /// The rates of the [`CLUSTER`] particles `first..first + CLUSTER`, all awake particles
    /// of this model, from one pass over `union`, the union of their rows
    /// ([`NeighbourList::cluster_row`]), where the model has such a pair loop; `None` where it
    /// has not, and each particle takes [`MaterialModel::rates`].
    fn cluster_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
        &self,
        _first: usize,
        _union: &[u32],
        _particles: &Particles<D>,
        _inputs: &PairInputs<D>,
        _ctx: &RatesContext<'_, D>,
    ) -> Option<[ParticleRates<D>; CLUSTER]> {
        None
    }

    /// Projects an updated particle back onto its admissible set, adding to `eps_p` the plastic
    /// strain the projection implies; `density_from_stress` says whether a stress-carrying
    /// model sets the density from its stress ([`soil::SoilDensity::ElasticStrain`]).
    fn constrain(
        &self,
        rho: &mut f64,
        sigma: &mut Tensor,
        eps_p: &mut f64,
        density_from_stress: bool,
    );

    /// The density a particle of stress `sigma` and plastic strain `eps_p` has where the density
    /// follows the stress (after a pass that changes the stress outside the integrator), or
    /// `None` where it does not.
    fn density_of_stress(&self, _sigma: &Tensor, _eps_p: f64) -> Option<f64> {
        None
    }

    /// The initial density of a particle of initial stress `sigma`: `vertical` is the
    /// geostatic vertical stress (negative), `hydrostatic` whether the block is under the
    /// hydrostatic state (by default the rest density).
    fn initial_density(
        &self,
        _sigma: &Tensor,
        _vertical: f64,
        _hydrostatic: bool,
        _density_from_stress: bool,
    ) -> f64 {
        self.density()
    }

    /// Adds the pair term of material particle `pair.f` to the momentum equation at a boundary
    /// particle, written as the material's own momentum equation writes it, so that the body
    /// receives the exact reaction. By default the stress form of a solid, with the model's
    /// wave speed in the artificial viscosity.
    #[inline(always)]
    fn add_reaction<const D: usize>(
        &self,
        pair: &BoundaryPair<D>,
        inputs: &PairInputs<D>,
        ctx: &RatesContext<'_, D>,
        sums: &mut BoundarySums<D>,
    ) {
        let pi = ctx.artificial_viscosity.map_or(0.0, |av| {
            av.pi(pair.approach, self.wave_speed(), pair.inv_rho_bf)
        });
        sums.stress
            .add(pair.m_f, &inputs.stress_over_rho2[pair.f], pi, &pair.grad_w);
    }

    /// The model's row of the device material table (`None`, the default: the device backend
    /// does not run this model).
    fn device_row(&self, _damping_rate: f64) -> Option<[f64; MATERIAL_STRIDE]> {
        None
    }
}

/// Reals per material in the device table: the words of each model's row ([`SoilRow`],
/// [`WaterRow`]).
pub const MATERIAL_STRIDE: usize = 8;

/// The slot of a row that holds the material's wave speed, the same in every row (the rigid
/// bodies' pass reads it for a material of either kind).
pub const WAVE_SPEED_SLOT: usize = std::mem::offset_of!(SoilRow, wave_speed) / size_of::<f64>();

const _: () = assert!(
    std::mem::offset_of!(WaterRow, sound_speed) / size_of::<f64>() == WAVE_SPEED_SLOT,
    "every row keeps the wave speed in one slot"
);

/// The words of a row of the device table (`row` of [`MATERIAL_STRIDE`] words).
pub(crate) fn row_words<T: ShaderStruct<f64>>(row: &T) -> [f64; MATERIAL_STRIDE] {
    const {
        assert!(
            T::WORDS == MATERIAL_STRIDE,
            "a row has MATERIAL_STRIDE words"
        )
    };
    row.words().try_into().expect("MATERIAL_STRIDE words")
}

/// The WGSL of the rows of the device material table, for a pass that binds the table as
/// `materials: array<real>`: `const MATERIAL_STRIDE`, the structs [`SoilRow`] and [`WaterRow`]
/// (declared from the Rust ones) with their loaders `soil_row(m)` and `water_row(m)` (`m` the
/// material's index; [`loader`]), and `material_wave_speed(m)`, the wave speed of a material of
/// either kind ([`WAVE_SPEED_SLOT`]).
pub fn device_rows_wgsl() -> String {
    format!(
        "const MATERIAL_STRIDE: u32 = {MATERIAL_STRIDE}u;\n{}\n{}\n{}\n{}\n\
         // The wave speed of material m of any kind (SoilRow.wave_speed, WaterRow.sound_speed).\n\
         fn material_wave_speed(m: u32) -> real {{\n    \
         return materials[m * MATERIAL_STRIDE + {WAVE_SPEED_SLOT}u];\n}}\n",
        SoilRow::wgsl(),
        WaterRow::wgsl(),
        loader::<f64, SoilRow>("soil_row", "materials", MATERIAL_STRIDE),
        loader::<f64, WaterRow>("water_row", "materials", MATERIAL_STRIDE),
    )
}

/// Declares the list of models: the [`Material`] enum and `each_model!`, which applies an
/// expression to whichever model a material is.
macro_rules! models {
    ($($(#[doc = $doc:literal])* $(#[cfg($cfg:meta)])? $variant:ident($model:ty)),* $(,)?) => {
        /// A material of the scene: which model, with its constants.
        #[derive(Clone, Debug)]
        pub enum Material {
            $($(#[doc = $doc])* $(#[cfg($cfg)])? $variant($model),)*
        }

        /// `each_model!(material, m => expr)`: `expr` with `m` bound to the model.
        macro_rules! each_model {
            ($value:expr, $m:ident => $body:expr) => {
                match $value {
                    $($(#[cfg($cfg)])? Material::$variant($m) => $body,)*
                }
            };
        }
    };
}

models! {
    /// Elastic-perfectly-plastic Drucker-Prager soil.
    Soil(DruckerPrager),
    /// Weakly compressible water (Tait equation of state).
    Water(Water),
    /// A linear elastic solid (a test of how a model is added).
    #[cfg(test)]
    Elastic(elastic::LinearElastic),
}

impl Material {
    /// The model's name.
    pub fn name(&self) -> &'static str {
        each_model!(self, m => MaterialModel::name(m))
    }

    /// Rest density, kg/m^3.
    pub fn density(&self) -> f64 {
        each_model!(self, m => MaterialModel::density(m))
    }

    /// Speed of sound at rest (P-wave speed for soil), m/s.
    pub fn wave_speed(&self) -> f64 {
        each_model!(self, m => MaterialModel::wave_speed(m))
    }

    /// Kinematic viscosity, m^2/s (0 if none).
    pub fn viscosity(&self) -> f64 {
        each_model!(self, m => MaterialModel::viscosity(m))
    }

    /// The viscous damping rate of the model for coefficient `xi`, 1/s.
    pub fn damping_rate(&self, xi: f64, h: f64) -> f64 {
        each_model!(self, m => MaterialModel::damping_rate(m, xi, h))
    }

    /// The particle kind of this material.
    pub fn kind(&self) -> Kind {
        each_model!(self, m => MaterialModel::kind(m))
    }

    /// The rates of particle `i`, a particle of this material.
    #[inline(always)]
    pub fn rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
        &self,
        i: usize,
        particles: &Particles<D>,
        inputs: &PairInputs<D>,
        neighbours: &NeighbourList<D>,
        ctx: &RatesContext<'_, D>,
    ) -> ParticleRates<D> {
        each_model!(self, m => MaterialModel::rates::<D, MOMENTUM, KINEMATICS>(m, i, particles, inputs, neighbours, ctx))
    }

    /// [`MaterialModel::cluster_rates`].
    #[inline(always)]
    pub fn cluster_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
        &self,
        first: usize,
        union: &[u32],
        particles: &Particles<D>,
        inputs: &PairInputs<D>,
        ctx: &RatesContext<'_, D>,
    ) -> Option<[ParticleRates<D>; CLUSTER]> {
        each_model!(self, m => MaterialModel::cluster_rates::<D, MOMENTUM, KINEMATICS>(m, first, union, particles, inputs, ctx))
    }

    /// [`MaterialModel::constrain`].
    #[inline(always)]
    pub fn constrain(
        &self,
        rho: &mut f64,
        sigma: &mut Tensor,
        eps_p: &mut f64,
        density_from_stress: bool,
    ) {
        each_model!(self, m => MaterialModel::constrain(m, rho, sigma, eps_p, density_from_stress))
    }

    /// [`MaterialModel::density_of_stress`].
    #[inline(always)]
    pub fn density_of_stress(&self, sigma: &Tensor, eps_p: f64) -> Option<f64> {
        each_model!(self, m => MaterialModel::density_of_stress(m, sigma, eps_p))
    }

    /// [`MaterialModel::initial_density`].
    pub fn initial_density(
        &self,
        sigma: &Tensor,
        vertical: f64,
        hydrostatic: bool,
        density_from_stress: bool,
    ) -> f64 {
        each_model!(self, m => MaterialModel::initial_density(m, sigma, vertical, hydrostatic, density_from_stress))
    }

    /// [`MaterialModel::add_reaction`].
    #[inline(always)]
    pub fn add_reaction<const D: usize>(
        &self,
        pair: &BoundaryPair<D>,
        inputs: &PairInputs<D>,
        ctx: &RatesContext<'_, D>,
        sums: &mut BoundarySums<D>,
    ) {
        each_model!(self, m => MaterialModel::add_reaction(m, pair, inputs, ctx, sums))
    }

    /// [`MaterialModel::device_row`].
    pub fn device_row(&self, damping_rate: f64) -> Option<[f64; MATERIAL_STRIDE]> {
        each_model!(self, m => MaterialModel::device_row(m, damping_rate))
    }

    /// The water model, if this is water (the walls' pressure follows its equation of state).
    pub fn as_water(&self) -> Option<&Water> {
        match self {
            Material::Water(w) => Some(w),
            _ => None,
        }
    }
}

#[cfg(test)]
mod row_tests {
    use super::*;
    use crate::shader_types::ShaderValue;

    /// Each row has the table's stride of words, and the wave speed sits in the same slot of
    /// each.
    #[test]
    fn rows_fill_the_stride_and_share_the_wave_speed_slot() {
        assert_eq!(<SoilRow as ShaderValue<f64>>::WORDS, MATERIAL_STRIDE);
        assert_eq!(<WaterRow as ShaderValue<f64>>::WORDS, MATERIAL_STRIDE);
        let soil = SoilRow {
            wave_speed: 7.0,
            ..SoilRow::default()
        };
        let water = WaterRow {
            sound_speed: 7.0,
            ..WaterRow::default()
        };
        assert_eq!(soil.words()[WAVE_SPEED_SLOT], 7.0);
        assert_eq!(water.words()[WAVE_SPEED_SLOT], 7.0);
        let wgsl = device_rows_wgsl();
        assert!(wgsl.contains("fn soil_row(m: u32) -> SoilRow {"));
        assert!(wgsl.contains("materials[o + 7u]"));
    }
}
