//! Fitting the paper's current network (eq. 14) to scattered samples of F,
//! with an optional held-out evaluation against time interpolation.

use super::CurrentSample;
use super::build::{TrainingSet, fit_network};
use super::mlp::Mlp;
use super::network_field::{HoldoutReport, NETWORK_FORMAT, NetworkModel};
use super::trainbr::{EpochRecord, TrainbrOptions, rmse};
use crate::error::Result;
use crate::frames::{LatLon, LocalFrame};
use std::collections::BTreeMap;

/// Which samples to hold out of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Holdout {
    /// Fit every sample.
    None,
    /// Hold out every n-th time stamp (n = 4: the 4th, 8th, … distinct times).
    EveryNthTime(usize),
}

/// Splits samples into (training, held out) by time stamp.
pub fn split(samples: &[CurrentSample], holdout: Holdout) -> (Vec<CurrentSample>, Vec<CurrentSample>) {
    let Holdout::EveryNthTime(n) = holdout else { return (samples.to_vec(), Vec::new()) };
    let mut times: Vec<f64> = samples.iter().map(|s| s.t_unix_s).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let held: Vec<f64> = times.iter().enumerate().filter(|(k, _)| n > 0 && (k + 1) % n == 0).map(|(_, t)| *t).collect();
    samples.iter().partition(|s| !held.contains(&s.t_unix_s))
}

fn set(samples: &[CurrentSample], frame: &LocalFrame, epoch: f64) -> TrainingSet {
    samples
        .iter()
        .map(|s| {
            let q = frame.to_local(LatLon { lat_deg: s.lat_deg, lon_deg: s.lon_deg });
            (vec![q.x, q.y, s.t_unix_s - epoch], vec![s.u_mps, s.v_mps])
        })
        .unzip()
}

/// The reference a network competes with on held-out times: at the same
/// location, linear interpolation in time between the nearest earlier and
/// later training samples (the gridded, time-interpolated field). Returns,
/// for the held-out samples that have both neighbours, (index, u, v).
pub fn time_interpolation_reference(train: &[CurrentSample], held: &[CurrentSample]) -> Vec<(usize, f64, f64)> {
    let key = |s: &CurrentSample| ((s.lon_deg * 1e6).round() as i64, (s.lat_deg * 1e6).round() as i64);
    let mut by_cell: BTreeMap<(i64, i64), Vec<&CurrentSample>> = BTreeMap::new();
    for s in train {
        by_cell.entry(key(s)).or_default().push(s);
    }
    for v in by_cell.values_mut() {
        v.sort_by(|a, b| a.t_unix_s.total_cmp(&b.t_unix_s));
    }
    held.iter()
        .enumerate()
        .filter_map(|(i, h)| {
            let cell = by_cell.get(&key(h))?;
            let k = cell.partition_point(|s| s.t_unix_s < h.t_unix_s);
            let (a, b) = (cell.get(k.checked_sub(1)?)?, cell.get(k)?);
            let f = (h.t_unix_s - a.t_unix_s) / (b.t_unix_s - a.t_unix_s);
            Some((i, a.u_mps + f * (b.u_mps - a.u_mps), a.v_mps + f * (b.v_mps - a.v_mps)))
        })
        .collect()
}

fn rmse_of(pairs: impl Iterator<Item = ((f64, f64), (f64, f64))>) -> Vec<f64> {
    let (mut su, mut sv, mut n) = (0.0, 0.0, 0usize);
    for ((pu, pv), (tu, tv)) in pairs {
        su += (pu - tu).powi(2);
        sv += (pv - tv).powi(2);
        n += 1;
    }
    let n = n.max(1) as f64;
    vec![(su / n).sqrt(), (sv / n).sqrt()]
}

/// How to fit a current network.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Hidden units s.
    pub hidden: usize,
    /// Seed of the Nguyen–Widrow initial weights.
    pub seed: u64,
    /// Samples held out for evaluation.
    pub holdout: Holdout,
    /// Origin of the input frame (default: the centre of the samples' bounding box).
    pub origin: Option<LatLon>,
    /// trainbr's parameters.
    pub trainbr: TrainbrOptions,
}

/// Fits a network to `samples` (time measured from the earliest sample).
/// Refused, naming `sources`: a hold-out every n-th time with n < 2 (n = 1
/// would hold out everything), samples outside the latitude/longitude
/// ranges or with implausible velocities, and fewer training samples than
/// [`super::build::min_fit_samples`] or more hidden units than
/// [`super::trainbr::MAX_HIDDEN`].
pub fn fit_samples(
    samples: &[CurrentSample],
    sources: Vec<String>,
    o: &FitOptions,
    progress: &mut dyn FnMut(&EpochRecord),
) -> Result<NetworkModel> {
    let (hidden, seed, holdout, origin, options) = (o.hidden, o.seed, o.holdout, o.origin, &o.trainbr);
    let file = sources.join(", ");
    let data = |message: String| crate::error::Error::Data { file: file.clone(), message };
    if let Holdout::EveryNthTime(n) = holdout {
        if n < 2 {
            return Err(data(format!(
                "hold-out every {n}th time stamp: the valid range is 2 or more (1 would hold out every sample, leaving none to fit); give 2 or more, or no hold-out"
            )));
        }
    }
    if let Some(o) = origin {
        if let Some(p) = super::latitude_problem(o.lat_deg).or_else(|| super::longitude_problem(o.lon_deg)) {
            return Err(data(format!("frame origin: {p}")));
        }
    }
    for (k, s) in samples.iter().enumerate() {
        let problem = super::latitude_problem(s.lat_deg)
            .or_else(|| super::longitude_problem(s.lon_deg))
            .or_else(|| super::velocity_problem(s.u_mps).map(|p| format!("u {p}")))
            .or_else(|| super::velocity_problem(s.v_mps).map(|p| format!("v {p}")))
            .or_else(|| (!s.t_unix_s.is_finite()).then(|| format!("time {} is not finite", s.t_unix_s)));
        if let Some(p) = problem {
            return Err(data(format!("sample {k} (lon {}, lat {}): {p}", s.lon_deg, s.lat_deg)));
        }
    }
    let bbox = samples.iter().fold((f64::MAX, f64::MIN, f64::MAX, f64::MIN), |b, s| {
        (b.0.min(s.lon_deg), b.1.max(s.lon_deg), b.2.min(s.lat_deg), b.3.max(s.lat_deg))
    });
    let origin = origin.unwrap_or(LatLon { lat_deg: 0.5 * (bbox.2 + bbox.3), lon_deg: 0.5 * (bbox.0 + bbox.1) });
    let frame = LocalFrame::new(origin);
    let epoch = samples.iter().map(|s| s.t_unix_s).fold(f64::INFINITY, f64::min);
    let (train, held) = split(samples, holdout);
    super::build::check_fit_size(train.len(), hidden, &file)?;
    let train_set = set(&train, &frame, epoch);
    let (network, training): (Mlp, _) = fit_network(&train_set, hidden, seed, options, &file, progress)?;
    let holdout_report = (!held.is_empty()).then(|| {
        let held_set = set(&held, &frame, epoch);
        let reference = time_interpolation_reference(&train, &held);
        let predictions: Vec<(f64, f64)> = held_set
            .0
            .iter()
            .map(|x| {
                let y = network.predict_vec(x);
                (y[0], y[1])
            })
            .collect();
        let truth = |i: usize| (held[i].u_mps, held[i].v_mps);
        HoldoutReport {
            rule: match holdout {
                Holdout::EveryNthTime(n) => format!("every {n}th time stamp held out ({} samples)", held.len()),
                Holdout::None => unreachable!(),
            },
            samples: held.len(),
            rmse_network_mps: rmse(&network, &held_set.0, &held_set.1),
            rmse_reference_mps: (!reference.is_empty()).then(|| rmse_of(reference.iter().map(|&(i, u, v)| ((u, v), truth(i))))),
            reference: (!reference.is_empty()).then(|| {
                let net_same = rmse_of(reference.iter().map(|&(i, _, _)| (predictions[i], truth(i))));
                format!(
                    "linear interpolation in time at the same cell between the neighbouring training times, on the {} held-out samples that have both neighbours (network RMSE on those: u {:.4}, v {:.4} m/s)",
                    reference.len(),
                    net_same[0],
                    net_same[1]
                )
            }),
        }
    });
    Ok(NetworkModel {
        format: NETWORK_FORMAT.to_string(),
        origin,
        epoch_unix_s: epoch,
        sources,
        samples: train.len(),
        network,
        training,
        holdout: holdout_report,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(lon: f64, t: f64, u: f64) -> CurrentSample {
        CurrentSample { lon_deg: lon, lat_deg: 39.0, t_unix_s: t, u_mps: u, v_mps: -u }
    }

    #[test]
    fn every_fourth_time_is_held_out_and_the_reference_interpolates() {
        let samples: Vec<_> =
            (0..8).flat_map(|k| [s(-73.0, 3600.0 * k as f64, k as f64), s(-73.1, 3600.0 * k as f64, 1.0)]).collect();
        let (train, held) = split(&samples, Holdout::EveryNthTime(4));
        assert_eq!(held.len(), 4);
        assert!(held.iter().all(|h| h.t_unix_s == 3.0 * 3600.0 || h.t_unix_s == 7.0 * 3600.0));
        let r = time_interpolation_reference(&train, &held);
        // The last time has no later neighbour; hour 3 interpolates hours 2 and 4 exactly (u = k).
        assert_eq!(r.len(), 2);
        for (i, u, v) in r {
            assert!((u - held[i].u_mps).abs() < 1e-12 && (v - held[i].v_mps).abs() < 1e-12);
        }
    }

    fn options(hidden: usize, holdout: Holdout) -> FitOptions {
        FitOptions {
            hidden,
            seed: 1,
            holdout,
            origin: None,
            trainbr: TrainbrOptions { epochs: 2, ..Default::default() },
        }
    }

    fn fit_err(samples: &[CurrentSample], o: &FitOptions) -> String {
        fit_samples(samples, vec!["f.csv".into()], o, &mut |_| {}).unwrap_err().to_string()
    }

    #[test]
    fn bad_fits_are_refused_naming_the_data() {
        let many: Vec<_> = (0..40).map(|k| s(-73.0 + 0.01 * k as f64, 3600.0 * (k % 4) as f64, 0.1)).collect();
        // Too few samples for the weights.
        let e = fit_err(&many[..1], &options(10, Holdout::None));
        assert!(e.contains("f.csv") && e.contains("1 training samples") && e.contains("at least 31"), "{e}");
        // Hidden units past the range, refused before any allocation.
        let e = fit_err(&many, &options(100_000, Holdout::None));
        assert!(e.contains("f.csv") && e.contains("valid range is 1 to 500") && e.contains("TiB"), "{e}");
        // A hold-out of every 0th or 1st time.
        for n in [0, 1] {
            let e = fit_err(&many, &options(2, Holdout::EveryNthTime(n)));
            assert!(e.contains("f.csv") && e.contains("valid range is 2 or more"), "{e}");
        }
        // A latitude of 95 degrees.
        let mut bad = many.clone();
        bad[3].lat_deg = 95.0;
        let e = fit_err(&bad, &options(2, Holdout::None));
        assert!(e.contains("f.csv") && e.contains("sample 3") && e.contains("latitude 95 is outside [-90, 90]"), "{e}");
        // And a good one goes through.
        assert!(fit_samples(&many, vec!["f.csv".into()], &options(2, Holdout::None), &mut |_| {}).is_ok());
    }
}
