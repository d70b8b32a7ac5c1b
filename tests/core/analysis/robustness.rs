//! Weird but valid signals give partial results, never NaN or infinity; bad input errors.

use std::f64::consts::TAU;
use std::fmt;

use quartercar::analysis::{AnalysisContext, AnalysisError, TestKind, analyse_displacement};
use quartercar::model::params::Params;
use serde::Serialize;
use serde::ser::{self, Impossible};

use super::common::{Gaussian, damped_release, tracker_track};

/// A serializer that only checks that every number it meets is finite.
#[derive(Default)]
struct FiniteCheck {
    path: Vec<&'static str>,
    numbers: usize,
    bad: Vec<String>,
}

#[derive(Debug)]
struct Never(String);

impl fmt::Display for Never {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Never {}

impl ser::Error for Never {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Never(msg.to_string())
    }
}

impl FiniteCheck {
    fn number(&mut self, v: f64) {
        self.numbers += 1;
        if !v.is_finite() {
            self.bad.push(format!("{} = {v}", self.path.join(".")));
        }
    }
}

macro_rules! ignore {
    ($($name:ident: $t:ty),*) => {
        $(fn $name(self, _: $t) -> Result<(), Never> { Ok(()) })*
    };
}

impl ser::Serializer for &mut FiniteCheck {
    type Ok = ();
    type Error = Never;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Impossible<(), Never>;
    type SerializeTupleVariant = Impossible<(), Never>;
    type SerializeMap = Impossible<(), Never>;
    type SerializeStruct = Self;
    type SerializeStructVariant = Impossible<(), Never>;

    ignore!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_u8: u8, serialize_u16: u16, serialize_u32: u32,
        serialize_u64: u64, serialize_char: char, serialize_str: &str, serialize_bytes: &[u8],
        serialize_unit_struct: &'static str);

    fn serialize_f32(self, v: f32) -> Result<(), Never> {
        self.number(f64::from(v));
        Ok(())
    }
    fn serialize_f64(self, v: f64) -> Result<(), Never> {
        self.number(v);
        Ok(())
    }
    fn serialize_none(self) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_some<T: ?Sized + Serialize>(self, v: &T) -> Result<(), Never> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), Never> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        v: &T,
    ) -> Result<(), Never> {
        v.serialize(self)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self, Never> {
        Ok(self)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self, Never> {
        Ok(self)
    }
    fn serialize_tuple_struct(
        self,
        name: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, Never> {
        Err(Never(format!("unexpected tuple struct {name}")))
    }
    fn serialize_tuple_variant(
        self,
        name: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, Never> {
        Err(Never(format!("unexpected tuple variant {name}")))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Never> {
        Err(Never("unexpected map".into()))
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, Never> {
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        name: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, Never> {
        Err(Never(format!("unexpected struct variant {name}")))
    }
}

impl ser::SerializeSeq for &mut FiniteCheck {
    type Ok = ();
    type Error = Never;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Never> {
        v.serialize(&mut **self)
    }
    fn end(self) -> Result<(), Never> {
        Ok(())
    }
}

impl ser::SerializeTuple for &mut FiniteCheck {
    type Ok = ();
    type Error = Never;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Never> {
        v.serialize(&mut **self)
    }
    fn end(self) -> Result<(), Never> {
        Ok(())
    }
}

impl ser::SerializeStruct for &mut FiniteCheck {
    type Ok = ();
    type Error = Never;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        key: &'static str,
        v: &T,
    ) -> Result<(), Never> {
        self.path.push(key);
        let result = v.serialize(&mut **self);
        self.path.pop();
        result
    }
    fn end(self) -> Result<(), Never> {
        Ok(())
    }
}

/// Analyses (t, z) and checks that every serialized number is finite.
fn assert_all_finite(name: &str, t: &[f64], z: &[f64], ctx: &AnalysisContext) {
    let a = analyse_displacement(t, z, ctx).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(
        a.spectrum.frequencies_hz.len(),
        a.spectrum.amplitudes_m.len()
    );
    let mut check = FiniteCheck::default();
    a.serialize(&mut check).unwrap();
    assert!(check.numbers > 20, "{name}: {} numbers", check.numbers);
    assert!(check.bad.is_empty(), "{name}: {:?}", check.bad);
}

fn grid(n: usize, fs: f64) -> Vec<f64> {
    (0..n).map(|i| i as f64 / fs).collect()
}

#[test]
fn weird_but_valid_signals_give_finite_partial_results() {
    let t = grid(600, 60.0);
    let mut noise = Gaussian::new(11);
    let white: Vec<f64> = t.iter().map(|_| 0.37 + 0.001 * noise.sample()).collect();
    let step: Vec<f64> = t
        .iter()
        .map(|&t| if t < 3.0 { 0.55 } else { 0.37 })
        .collect();
    let ramp: Vec<f64> = t.iter().map(|&t| 0.3 + 0.01 * t).collect();
    let undamped: Vec<f64> = t
        .iter()
        .map(|&t| 0.37 + 0.05 * (TAU * 1.7 * t).cos())
        .collect();
    let above_nyquist: Vec<f64> = t.iter().map(|&t| (TAU * 47.0 * t).sin()).collect();
    let mut spike = vec![0.37; 600];
    spike[300] = 0.5;
    let pushed_down = damped_release(1.7, 0.2, 0.37, -0.1, 0.0);
    let pushed: Vec<f64> = t.iter().map(|&t| pushed_down(t)).collect();
    let (t_noisy, z_noisy) = tracker_track(3.0, 3, damped_release(2.47, 0.15, 0.37, 0.18, 0.2));
    // Dropped frames: irregular times.
    let (t_dropped, z_dropped): (Vec<f64>, Vec<f64>) = t_noisy
        .iter()
        .zip(&z_noisy)
        .enumerate()
        .filter(|(i, _)| i % 37 != 5)
        .map(|(_, (t, z))| (*t, *z))
        .unzip();
    let short = grid(8, 60.0);
    let short_z: Vec<f64> = short.iter().map(|&t| (TAU * 2.0 * t).sin()).collect();
    let cases: [(&str, &[f64], &[f64]); 10] = [
        ("white noise", &t, &white),
        ("step", &t, &step),
        ("ramp", &t, &ramp),
        ("undamped sine", &t, &undamped),
        ("sine above Nyquist", &t, &above_nyquist),
        ("single spike", &t, &spike),
        ("pushed down", &t, &pushed),
        ("noisy 3 s track", &t_noisy, &z_noisy),
        ("dropped frames", &t_dropped, &z_dropped),
        ("eight samples", &short, &short_z),
    ];
    let with_params = AnalysisContext {
        params: Some(Params {
            m_s: 1.6,
            m_u: 0.6,
            k_s: 200.0,
            c_s: 8.0,
            k_t: 10_000.0,
            c_t: 0.0,
        }),
        road_amplitude_m: Some(0.01),
        ..AnalysisContext::free()
    };
    let contexts = [
        with_params,
        AnalysisContext {
            test: TestKind::Forced,
            ..with_params
        },
        AnalysisContext {
            test: TestKind::Forced,
            excitation_frequency_hz: Some(2.9),
            ..with_params
        },
    ];
    for (name, t, z) in cases {
        for ctx in &contexts {
            assert_all_finite(name, t, z, ctx);
        }
    }
}

#[test]
fn a_push_down_release_uses_the_negative_peaks() {
    let t = grid(600, 60.0);
    let release = damped_release(1.7, 0.2, 0.37, -0.1, 0.0);
    let z: Vec<f64> = t.iter().map(|&t| release(t)).collect();
    let a = analyse_displacement(&t, &z, &AnalysisContext::free()).unwrap();
    let free = a.free.unwrap();
    assert!((free.initial_displacement_m + 0.1).abs() < 1e-6);
    let fit = free.damped_sine_fit.unwrap();
    assert!(
        (fit.natural_frequency_hz - 1.7).abs() < 1e-6 && (fit.damping_ratio - 0.2).abs() < 1e-6
    );
    let log = free.log_decrement.unwrap();
    assert!((log.damping_ratio - 0.2).abs() < 2e-3, "{log:?}");
    // The first overshoot of a push-down is above the rest value.
    assert!(a.summary.overshoot.unwrap().fraction > 0.5);
}

#[test]
fn out_of_range_context_values_are_errors() {
    let t = grid(100, 60.0);
    let z: Vec<f64> = t.iter().map(|&t| t.sin()).collect();
    let ctx = AnalysisContext {
        excitation_frequency_hz: Some(-2.9),
        ..AnalysisContext::forced()
    };
    assert_eq!(
        analyse_displacement(&t, &z, &ctx).unwrap_err(),
        AnalysisError::InvalidContext {
            field: "excitation_frequency_hz",
            value: -2.9
        }
    );
    let ctx = AnalysisContext {
        road_amplitude_m: Some(f64::NAN),
        ..AnalysisContext::forced()
    };
    assert!(matches!(
        analyse_displacement(&t, &z, &ctx),
        Err(AnalysisError::InvalidContext {
            field: "road_amplitude_m",
            ..
        })
    ));
    let mut huge = z.clone();
    huge[3] = 1e12;
    assert_eq!(
        analyse_displacement(&t, &huge, &AnalysisContext::free()).unwrap_err(),
        AnalysisError::TooLarge {
            channel: "z",
            index: 3
        }
    );
}
