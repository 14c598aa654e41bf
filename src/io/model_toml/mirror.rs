//! `[mirror]`: copying `*_r` items to `*_l`, reflected through z = 0.

use super::*;

impl Reader<'_> {
    pub(super) fn mirror(&self, f: &mut FileToml, m: &MirrorToml) -> Result<(), ModelTomlError> {
        let from = m.from.get_ref().as_str();
        let to = m.to.as_str();
        if from.is_empty() || from == to {
            return Err(self.invalid(
                &m.from,
                "[mirror]",
                "`from` and `to` must be different, non-empty suffixes",
            ));
        }
        let rename = |s: &str| -> String {
            match s.strip_suffix(from) {
                Some(stem) => format!("{stem}{to}"),
                None => s.to_string(),
            }
        };
        let rs = |s: &Spanned<String>| Spanned::new(s.span(), rename(s.get_ref()));
        let flip = |a: [f64; 3]| [a[0], a[1], -a[2]];
        let flip_i = |i: [f64; 6]| [i[0], i[1], i[2], i[3], -i[4], -i[5]];
        let is_src = |s: &Spanned<String>| s.get_ref().ends_with(from);
        let conflict = |names: Vec<&Spanned<String>>, what: &str| -> Result<(), ModelTomlError> {
            for n in &names {
                if is_src(n) {
                    let target = rename(n.get_ref());
                    if names.iter().any(|o| o.get_ref() == &target) {
                        return Err(self.invalid(
                            n,
                            format!("{what} '{}'", n.get_ref()),
                            format!("[mirror] would create '{target}', which is also defined explicitly; remove one"),
                        ));
                    }
                }
            }
            Ok(())
        };
        conflict(f.body.iter().map(|b| &b.name).collect(), "body")?;
        conflict(f.joint.iter().map(|b| &b.name).collect(), "joint")?;
        conflict(f.frame.iter().map(|b| &b.name).collect(), "frame")?;
        conflict(f.muscle.iter().map(|b| &b.name).collect(), "muscle")?;
        let mut bodies = Vec::new();
        for b in f.body.iter().filter(|b| is_src(&b.name)) {
            let mut c = b.clone();
            c.name = rs(&b.name);
            c.com = b.com.map(flip);
            c.inertia = b.inertia.map(flip_i);
            // The same landmarks, reflected; masses and lengths stay.
            match &mut c.vaughan {
                Some(VaughanToml::Thigh { hip, knee, .. }) => {
                    *hip = flip(*hip);
                    *knee = flip(*knee);
                }
                Some(VaughanToml::Calf { knee, ankle }) => {
                    *knee = flip(*knee);
                    *ankle = flip(*ankle);
                }
                Some(VaughanToml::Foot { heel, toe, .. }) => {
                    *heel = flip(*heel);
                    *toe = flip(*toe);
                }
                None => {}
            }
            for p in &mut c.part {
                p.com = flip(p.com);
                p.offset = flip(p.offset);
                p.inertia = flip_i(p.inertia);
            }
            bodies.push(c);
        }
        f.body.extend(bodies);
        let mut joints = Vec::new();
        for j in f.joint.iter().filter(|j| is_src(&j.name)) {
            let mut c = j.clone();
            c.name = rs(&j.name);
            c.parent = rs(&j.parent);
            c.child = rs(&j.child);
            c.parent_offset = flip(j.parent_offset);
            c.child_offset = flip(j.child_offset);
            for k in &mut c.coordinates {
                k.name = rs(&k.name);
            }
            joints.push(c);
        }
        f.joint.extend(joints);
        let mut frames = Vec::new();
        for fr in f.frame.iter().filter(|fr| is_src(&fr.name)) {
            let mut c = fr.clone();
            c.name = rs(&fr.name);
            c.body = rs(&fr.body);
            c.translation = flip(fr.translation);
            frames.push(c);
        }
        f.frame.extend(frames);
        let mirror_points = |pts: &[PointToml]| -> Vec<PointToml> {
            pts.iter()
                .map(|p| PointToml {
                    name: p.name.clone(),
                    frame: rs(&p.frame),
                    at: p.at.map(flip),
                    lumped: p
                        .lumped
                        .as_ref()
                        .map(|l| l.iter().map(|a| flip(*a)).collect()),
                })
                .collect()
        };
        let mut muscles = Vec::new();
        for mu in f.muscle.iter().filter(|mu| is_src(&mu.name)) {
            let mut c = mu.clone();
            c.name = rs(&mu.name);
            c.path = mirror_points(&mu.path);
            c.alternatives = mu
                .alternatives
                .iter()
                .map(|(k, v)| (k.clone(), mirror_points(v)))
                .collect();
            c.tendon_at = mu.tendon_at.as_ref().map(|t| {
                Spanned::new(
                    t.span(),
                    t.get_ref().iter().map(|(k, v)| (rename(k), *v)).collect(),
                )
            });
            muscles.push(c);
        }
        f.muscle.extend(muscles);
        Ok(())
    }
}
