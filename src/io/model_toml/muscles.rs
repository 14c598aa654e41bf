//! Muscles of the TOML model format: components (lumping), paths, alternatives, tendons.

use super::*;

impl Reader<'_> {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn muscle(
        &self,
        m: &MuscleToml,
        unit: AngleUnit,
        frames: &HashMap<String, FrameDef>,
        frame_names: &[String],
        coordinate_names: &[String],
        coordinate_kinds: &HashMap<String, CoordinateKind>,
    ) -> Result<(MuscleSpec, Option<Posture>), ModelTomlError> {
        let name = m.name.get_ref().clone();
        let ctx = format!("muscle '{name}'");
        let explicit = [m.max_isometric_force, m.pennation, m.optimal_fiber_length];
        let (f0, pennation, lo) = if m.component.is_empty() {
            match explicit {
                [Some(f), Some(p), Some(l)] => (f, p, l),
                _ => {
                    return Err(self.invalid(
                        &m.name,
                        ctx,
                        "give max_isometric_force (N), pennation (angle unit) and \
                         optimal_fiber_length (m), or [[muscle.component]] rows to lump",
                    ));
                }
            }
        } else {
            if explicit.iter().any(Option::is_some) {
                return Err(self.invalid(
                    &m.name,
                    ctx,
                    "a lumped muscle takes F0, pennation and Lo from its [[muscle.component]] rows \
                     (eqs. 4.1–4.3); remove the explicit values",
                ));
            }
            let rows: Vec<LumpComponent> = m
                .component
                .iter()
                .map(|c| LumpComponent {
                    max_isometric_force: c.max_isometric_force,
                    pennation: c.pennation,
                    optimal_fiber_length: c.optimal_fiber_length,
                })
                .collect();
            let l = lump(&rows).ok_or_else(|| {
                self.invalid(
                    &m.name,
                    ctx.clone(),
                    "component forces must sum to a positive F0",
                )
            })?;
            (l.max_isometric_force, l.pennation, l.optimal_fiber_length)
        };
        let forces: Vec<f64> = m.component.iter().map(|c| c.max_isometric_force).collect();
        let convert = |points: &[PointToml],
                       what: &str|
         -> Result<Vec<PathPointSpec>, ModelTomlError> {
            points
                .iter()
                .map(|p| {
                    let pctx = format!("{ctx}, {what} point '{}'", p.name);
                    let fr = frames
                        .get(p.frame.get_ref())
                        .ok_or_else(|| self.unknown(&p.frame, pctx.clone(), "frame", frame_names))?;
                    let local = match (&p.at, &p.lumped) {
                        (Some(a), None) => v3(*a),
                        (None, Some(list)) => {
                            if list.len() != forces.len() {
                                return Err(self.invalid(
                                    &p.frame,
                                    pctx,
                                    format!(
                                        "`lumped` has {} locations but the muscle has {} \
                                         [[muscle.component]] rows",
                                        list.len(),
                                        forces.len()
                                    ),
                                ));
                            }
                            let pts: Vec<Vec3> = list.iter().map(|a| v3(*a)).collect();
                            lump_point(&forces, &pts).ok_or_else(|| {
                                self.invalid(&p.frame, pctx.clone(), "cannot lump: component forces sum to ≤ 0")
                            })?
                        }
                        _ => {
                            return Err(self.invalid(
                                &p.frame,
                                pctx,
                                "give exactly one of `at = [x, y, z]` or `lumped = [[x, y, z], ...]`",
                            ));
                        }
                    };
                    Ok(PathPointSpec {
                        name: p.name.clone(),
                        body: fr.body.clone(),
                        location: fr.translation + fr.scale.component_mul(&local),
                        kind: PathPointSpecKind::Fixed,
                    })
                })
                .collect()
        };
        let path = convert(&m.path, "path")?;
        let alternative_paths = m
            .alternatives
            .iter()
            .map(|(n, pts)| Ok((n.clone(), convert(pts, &format!("alternative '{n}'"))?)))
            .collect::<Result<Vec<_>, ModelTomlError>>()?;
        let posture = match (&m.tendon_length, &m.tendon_at) {
            (Some(t), None) => {
                if !t.is_finite() || *t < 0.0 {
                    return Err(self.invalid(
                        &m.name,
                        ctx,
                        format!("tendon_length = {t} m must be finite and ≥ 0"),
                    ));
                }
                None
            }
            (None, Some(at)) => {
                let mut out = Vec::new();
                for (c, v) in at.get_ref() {
                    if !coordinate_names.contains(c) {
                        let s = Spanned::new(at.span(), c.clone());
                        return Err(self.unknown(
                            &s,
                            format!("{ctx}, tendon_at"),
                            "coordinate",
                            coordinate_names,
                        ));
                    }
                    let value = match coordinate_kinds[c] {
                        CoordinateKind::Rotational => unit.to_rad(*v),
                        CoordinateKind::Translational => *v,
                    };
                    out.push((c.clone(), value));
                }
                Some(out)
            }
            _ => {
                return Err(self.invalid(
                    &m.name,
                    ctx,
                    "give exactly one of `tendon_length` (m) or `tendon_at = { coordinate = angle, \
                     ... }` (the posture where the fibre is at Lo)",
                ));
            }
        };
        let muscle = Muscle {
            name,
            path: Vec::new(),
            max_isometric_force: f0,
            optimal_fiber_length: lo,
            tendon_slack_length: m.tendon_length.unwrap_or(0.0),
            pennation_angle: unit.to_rad(pennation),
            max_contraction_velocity: m.max_contraction_velocity,
            min_control: m.min_control.unwrap_or(0.0),
            max_control: m.max_control.unwrap_or(1.0),
            model_kind: MuscleModelKind::Generic,
            curves: Default::default(),
            alternative_paths: Vec::new(),
        };
        Ok((
            MuscleSpec {
                muscle,
                path,
                alternative_paths,
            },
            posture,
        ))
    }
}
