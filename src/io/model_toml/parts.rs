//! Bodies and joints of the TOML model format.

use super::*;

impl Reader<'_> {
    pub(super) fn body(
        &self,
        b: &BodyToml,
        unit: AngleUnit,
    ) -> Result<crate::model::Body, ModelTomlError> {
        let name = b.name.get_ref().clone();
        let ctx = format!("body '{name}'");
        if !b.part.is_empty() {
            if b.mass.is_some() || b.com.is_some() || b.inertia.is_some() || b.vaughan.is_some() {
                return Err(self.invalid(
                    &b.name,
                    ctx,
                    "a body with [[body.part]] rows gets mass, com and inertia from them; remove \
                     mass/com/inertia/vaughan or the parts",
                ));
            }
            // Parallel-axis combination.
            let mut mass = 0.0;
            let mut first = Vec3::zeros();
            let mut placed = Vec::new();
            for p in &b.part {
                if !p.mass.is_finite() || p.mass <= 0.0 {
                    return Err(self.invalid(
                        &b.name,
                        ctx,
                        format!("part mass {} must be positive", p.mass),
                    ));
                }
                let r = axis_angle(&Vec3::z(), unit.to_rad(p.rotation_z));
                let c = v3(p.offset) + r * v3(p.com);
                let i = r * inertia_matrix(p.inertia) * r.transpose();
                mass += p.mass;
                first += c * p.mass;
                placed.push((p.mass, c, i));
            }
            let com = first / mass;
            let mut inertia = Mat3::zeros();
            for (m, c, i) in placed {
                let d = c - com;
                inertia += i + (Mat3::identity() * d.norm_squared() - d * d.transpose()) * m;
            }
            return Ok(crate::model::Body {
                name,
                mass,
                com,
                inertia,
            });
        }
        let (vm, vc) = match &b.vaughan {
            None => (None, None),
            Some(v) => {
                let r = match v {
                    VaughanToml::Thigh {
                        body_mass,
                        thigh_length,
                        mid_thigh_circumference,
                        hip,
                        knee,
                    } => vaughan::thigh_mass(*body_mass, *thigh_length, *mid_thigh_circumference)
                        .map(|m| (Some(m), Some(vaughan::thigh_com(&v3(*hip), &v3(*knee))))),
                    VaughanToml::Calf { knee, ankle } => {
                        Ok((None, Some(vaughan::calf_com(&v3(*knee), &v3(*ankle)))))
                    }
                    VaughanToml::Foot {
                        body_mass,
                        foot_length,
                        malleolus_height,
                        malleolus_width,
                        heel,
                        toe,
                    } => vaughan::foot_mass(
                        *body_mass,
                        *foot_length,
                        *malleolus_height,
                        *malleolus_width,
                    )
                    .map(|m| (Some(m), Some(vaughan::foot_com(&v3(*heel), &v3(*toe))))),
                };
                r.map_err(|e| self.invalid(&b.name, ctx.clone(), e.to_string()))?
            }
        };
        let mass = b.mass.or(vm).ok_or_else(|| {
            self.invalid(
                &b.name,
                ctx.clone(),
                "no mass: give `mass` (kg), a [body.vaughan] segment with a mass regression \
                 (thigh, foot), or [[body.part]] rows",
            )
        })?;
        let com = b.com.map(v3).or(vc).ok_or_else(|| {
            self.invalid(
                &b.name,
                ctx.clone(),
                "no centre of mass: give `com` (m) or [body.vaughan]",
            )
        })?;
        let inertia = b.inertia.map(inertia_matrix).ok_or_else(|| {
            self.invalid(
                &b.name,
                ctx.clone(),
                "no inertia: give `inertia = [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]` (kg·m² about the \
                 centre of mass); Vaughan's inertia regressions are not confirmed",
            )
        })?;
        Ok(crate::model::Body {
            name,
            mass,
            com,
            inertia,
        })
    }

    pub(super) fn joint(
        &self,
        j: &JointToml,
        unit: AngleUnit,
    ) -> Result<JointSpec, ModelTomlError> {
        let ctx = format!("joint '{}'", j.name.get_ref());
        let (kind, kinds): (JointKind, &[CoordinateKind]) = match j.kind {
            JointType::Pin => (JointKind::Pin, &[CoordinateKind::Rotational]),
            JointType::Planar => (
                JointKind::Planar,
                &[
                    CoordinateKind::Rotational,
                    CoordinateKind::Translational,
                    CoordinateKind::Translational,
                ],
            ),
            JointType::Weld => (JointKind::Weld, &[]),
        };
        if j.coordinates.len() != kinds.len() {
            return Err(self.invalid(
                &j.name,
                ctx,
                format!(
                    "a {} joint has {} coordinate(s) ({}), {} given",
                    match j.kind {
                        JointType::Pin => "pin",
                        JointType::Planar => "planar",
                        JointType::Weld => "weld",
                    },
                    kinds.len(),
                    match j.kind {
                        JointType::Pin => "the rotation about z",
                        JointType::Planar => "rotation about z, translation along x, along y",
                        JointType::Weld => "none",
                    },
                    j.coordinates.len()
                ),
            ));
        }
        let coordinates = j
            .coordinates
            .iter()
            .zip(kinds)
            .map(|(c, &k)| {
                let conv = |x: f64| match k {
                    CoordinateKind::Rotational => unit.to_rad(x),
                    CoordinateKind::Translational => x,
                };
                CoordinateSpec {
                    name: c.name.get_ref().clone(),
                    kind: k,
                    default_value: conv(c.default),
                    range: (conv(c.range[0]), conv(c.range[1])),
                    locked: c.locked,
                    clamped: c.clamped,
                }
            })
            .collect();
        let fixed = TransformAxis::fixed;
        let transform = match j.kind {
            JointType::Pin => SpatialTransform {
                rotations: [
                    TransformAxis::identity(Vec3::z(), 0),
                    fixed(Vec3::y()),
                    fixed(Vec3::x()),
                ],
                translations: [fixed(Vec3::x()), fixed(Vec3::y()), fixed(Vec3::z())],
            },
            JointType::Planar => SpatialTransform {
                rotations: [
                    TransformAxis::identity(Vec3::z(), 0),
                    fixed(Vec3::y()),
                    fixed(Vec3::x()),
                ],
                translations: [
                    TransformAxis::identity(Vec3::x(), 1),
                    TransformAxis::identity(Vec3::y(), 2),
                    fixed(Vec3::z()),
                ],
            },
            JointType::Weld => SpatialTransform {
                rotations: [fixed(Vec3::z()), fixed(Vec3::y()), fixed(Vec3::x())],
                translations: [fixed(Vec3::x()), fixed(Vec3::y()), fixed(Vec3::z())],
            },
        };
        Ok(JointSpec {
            name: j.name.get_ref().clone(),
            kind,
            parent: j.parent.get_ref().clone(),
            child: j.child.get_ref().clone(),
            parent_offset: Transform::from_pose(Mat3::identity(), v3(j.parent_offset)),
            child_offset: Transform::from_pose(Mat3::identity(), v3(j.child_offset)),
            coordinates,
            transform,
            velocity_product: crate::model::VelocityProduct::Exact,
        })
    }
}
