//! A design file read and checked ([`Design::parse_with`]): its TOML by
//! the schema ([`super::schema`]), every formula parsed with the names in
//! scope, masses, mirrors, forces and tables resolved, the parameters'
//! ranges, the start, the printed closed forms and the validity
//! conditions checked, and the equations compiled, so that every error
//! names its line and column.

use super::schema::*;
use super::*;

/// "coordinate 'theta'" or "velocity 'vtheta'" for state slot `i` of `q`
/// coordinates.
fn state_word(i: usize, q: usize, name: &str) -> String {
    if i < q {
        format!("coordinate '{name}'")
    } else {
        format!("velocity '{name}'")
    }
}

impl Design {
    /// Parses and checks the design file's `text`; a design given as text
    /// reads no table files ([`Design::parse_with`] and [`Design::read`]
    /// do).
    pub fn parse(text: &str) -> Result<Design, DesignError> {
        Design::parse_with(text, &|path| {
            Err(format!(
                "table '{path}': a design given as text reads no files; read the design from \
                 its file, whose directory the table's path is relative to"
            ))
        })
    }

    /// Parses and checks the design file's `text`, its response tables'
    /// texts from `tables`.
    /// A text longer than [`MAX_FILE_BYTES`] is refused before it is read
    /// as TOML.
    pub fn parse_with(text: &str, tables: TableSource) -> Result<Design, DesignError> {
        let at = |offset: usize, message: String| {
            let (line, column) = line_col(text, offset);
            DesignError {
                line,
                column,
                message,
            }
        };
        if text.len() > MAX_FILE_BYTES {
            return Err(at(0, too_long(text.len() as u64)));
        }
        let raw: RawDesign = toml::from_str(text).map_err(|e| {
            let offset = e.span().map_or(0, |s| s.start);
            at(offset, toml_message(text, offset, e.message()))
        })?;
        let q = raw.coordinates.len();
        if q == 0 || q > MAX_Q {
            return Err(at(
                0,
                format!("{q} coordinates: between 1 and {MAX_Q} are supported"),
            ));
        }
        let coordinates: Vec<String> = raw
            .coordinates
            .iter()
            .map(|c| c.get_ref().clone())
            .collect();
        for (i, c) in raw.coordinates.iter().enumerate() {
            if coordinates[..i].contains(c.get_ref()) {
                return Err(at(
                    c.span().start,
                    format!("coordinate '{}' named twice", c.get_ref()),
                ));
            }
        }
        let params: Vec<DesignParam> = raw
            .parameters
            .iter()
            .map(|(name, p)| {
                let unit = match &p.unit {
                    None => UnitKind::None,
                    Some(u) => UnitKind::from_name(u.get_ref()).ok_or_else(|| {
                        let kinds: Vec<&str> = UnitKind::ALL.iter().map(|k| k.name()).collect();
                        at(
                            u.span().start,
                            format!(
                                "unit = '{}' of parameter {name}: the kinds are {}",
                                u.get_ref(),
                                kinds.join(", ")
                            ),
                        )
                    })?,
                };
                let default = *p.default.get_ref();
                if p.min.is_some_and(|m| default < m) || p.max.is_some_and(|m| default > m) {
                    return Err(at(
                        p.default.span().start,
                        format!(
                            "parameter {name}: default = {default} is outside its own range [{}, {}]",
                            p.min.unwrap_or(f64::NEG_INFINITY),
                            p.max.unwrap_or(f64::INFINITY)
                        ),
                    ));
                }
                Ok(DesignParam {
                    name: name.clone(),
                    default,
                    min: p.min,
                    max: p.max,
                    symbol: p.symbol.clone().unwrap_or_else(|| name.clone()),
                    unit,
                })
            })
            .collect::<Result<_, DesignError>>()?;
        // Slots: coordinates, velocities, parameters, then X (beam only).
        let mut names: Vec<String> = coordinates.clone();
        names.extend(coordinates.iter().map(|c| format!("v{c}")));
        names.extend(params.iter().map(|p| p.name.clone()));
        let with_x: Vec<String> = names.iter().cloned().chain(["X".to_string()]).collect();
        let names_ref: Vec<&str> = names.iter().map(String::as_str).collect();
        let x_ref: Vec<&str> = with_x.iter().map(String::as_str).collect();
        let sites: RefCell<Vec<Site>> = RefCell::new(Vec::new());
        let formula = |s: &Spanned<String>, names: &[&str]| -> Result<Formula, DesignError> {
            let f = Formula::parse(s.get_ref(), names).map_err(|e: FormulaError| {
                // +1: the opening quote of the string.
                at(s.span().start + 1 + e.offset, e.message)
            })?;
            let (line, column) = line_col(text, s.span().start + 1);
            sites.borrow_mut().push(Site {
                line,
                column,
                text: s.get_ref().clone(),
                formula: f.clone(),
            });
            Ok(f)
        };
        let mut mass_names: Vec<String> = Vec::new();
        let mut masses = Vec::new();
        for m in &raw.masses {
            if mass_names.contains(m.name.get_ref()) {
                return Err(at(
                    m.name.span().start,
                    format!("mass '{}' named twice", m.name.get_ref()),
                ));
            }
            mass_names.push(m.name.get_ref().clone());
            let mass = formula(&m.mass, &names_ref)?;
            if let Some(&i) = mass.uses().iter().find(|&&i| i < 2 * q) {
                return Err(at(
                    m.mass.span().start,
                    format!(
                        "the mass of '{}' may depend on the parameters only, not on the {}",
                        m.name.get_ref(),
                        state_word(i, q, &names[i])
                    ),
                ));
            }
            let position = |f: &Spanned<String>| -> Result<Formula, DesignError> {
                let g = formula(f, &names_ref)?;
                if g.uses().iter().any(|&i| (q..2 * q).contains(&i)) {
                    return Err(at(
                        f.span().start,
                        "a position may depend on the coordinates and parameters only, \
                         not on velocities"
                            .into(),
                    ));
                }
                Ok(g)
            };
            masses.push(Mass {
                name: m.name.get_ref().clone(),
                mass,
                x: position(&m.x)?,
                y: position(&m.y)?,
            });
        }
        if masses.is_empty() {
            return Err(at(0, "no [[mass]]: a design needs at least one".into()));
        }
        let mass_index = |s: &Spanned<String>| -> Result<usize, DesignError> {
            mass_names
                .iter()
                .position(|n| n == s.get_ref())
                .ok_or_else(|| {
                    at(
                        s.span().start,
                        format!(
                            "no mass called '{}' (they are {})",
                            s.get_ref(),
                            mass_names.join(", ")
                        ),
                    )
                })
        };
        let mut table_list: Vec<Arc<Table>> = Vec::new();
        let mut table_texts: Vec<(String, String)> = Vec::new();
        // Validity conditions that keep each table's reads inside it.
        let mut table_valid: Vec<(String, Formula)> = Vec::new();
        let mut mirrors = Vec::new();
        for (number, m) in raw.mirrors.iter().enumerate() {
            let mass = mass_index(&m.mass)?;
            let normal = [
                formula(&m.normal[0], &names_ref)?,
                formula(&m.normal[1], &names_ref)?,
            ];
            let scale = m
                .scale
                .as_ref()
                .map(|s| formula(s, &names_ref))
                .transpose()?;
            let response = match &m.response {
                None => None,
                Some(r) => {
                    let path = r.table.get_ref();
                    let index = match table_texts.iter().position(|(p, _)| p == path) {
                        Some(i) => i,
                        None => {
                            let csv = tables(path).map_err(|e| at(r.table.span().start, e))?;
                            let t = Table::parse(&csv, path).map_err(|e| {
                                at(
                                    r.table.span().start,
                                    if e.line == 0 {
                                        format!("table '{path}': {}", e.message)
                                    } else {
                                        format!("table '{path}':{}: {}", e.line, e.message)
                                    },
                                )
                            })?;
                            table_list.push(Arc::new(t));
                            table_texts.push((path.clone(), csv));
                            table_list.len() - 1
                        }
                    };
                    let table = &table_list[index];
                    let wavelength = match (&r.wavelength, table.has_wavelength()) {
                        (Some(w), true) => Some(formula(w, &names_ref)?),
                        (None, false) => None,
                        (Some(w), false) => {
                            return Err(at(
                                w.span().start,
                                format!(
                                    "table '{path}' has no wavelength column, so the mirror \
                                     reads it at no wavelength: remove 'wavelength'"
                                ),
                            ))
                        }
                        (None, true) => {
                            return Err(at(
                                r.table.span().start,
                                format!(
                                    "table '{path}' has a wavelength axis: say where it is \
                                     read, response = {{ table = \"{path}\", wavelength = \
                                     \"...\" }}"
                                ),
                            ))
                        }
                    };
                    // ϑ = atan2(n_x, −n_y), the angle from −ŷ to n̂.
                    let angle = format!(
                        "atan2(({}), -({}))",
                        m.normal[0].get_ref(),
                        m.normal[1].get_ref()
                    );
                    // Inside the range reads are taken in (the ends and
                    // rounding past them included).
                    let ((lo, hi), (a, b)) = (table.angle_range(), table.angle_read_range());
                    let mut keep = vec![
                        (format!("{angle} - ({a:e})"), format!("ϑ ≥ {lo:.6}")),
                        (format!("({b:e}) - {angle}"), format!("ϑ ≤ {hi:.6}")),
                    ];
                    if let (Some(w), Some((lo, hi)), Some((a, b))) = (
                        &r.wavelength,
                        table.wavelength_range(),
                        table.wavelength_read_range(),
                    ) {
                        let w = w.get_ref();
                        keep.push((format!("({w}) - ({a:e})"), format!("λ ≥ {lo:.6}")));
                        keep.push((format!("({b:e}) - ({w})"), format!("λ ≤ {hi:.6}")));
                    }
                    for (text, bound) in keep {
                        let f = Formula::parse(&text, &names_ref)
                            .map_err(|e| at(r.table.span().start, e.message))?;
                        table_valid.push((
                            format!("mirror {} inside table {path} ({bound})", number + 1),
                            f,
                        ));
                    }
                    Some(Response {
                        table: index,
                        wavelength,
                    })
                }
            };
            mirrors.push(Mirror {
                mass,
                normal,
                scale,
                response,
            });
        }
        let forces = raw
            .forces
            .iter()
            .map(|f| {
                Ok(Force {
                    mass: mass_index(&f.mass)?,
                    f: [formula(&f.fx, &names_ref)?, formula(&f.fy, &names_ref)?],
                })
            })
            .collect::<Result<Vec<_>, DesignError>>()?;
        let generalised = raw
            .generalised
            .iter()
            .map(|g| {
                let k = coordinates
                    .iter()
                    .position(|c| c == g.coordinate.get_ref())
                    .ok_or_else(|| {
                        at(
                            g.coordinate.span().start,
                            format!("no coordinate called '{}'", g.coordinate.get_ref()),
                        )
                    })?;
                Ok((k, formula(&g.q, &names_ref)?))
            })
            .collect::<Result<Vec<_>, DesignError>>()?;
        let beam = match &raw.beam {
            Some(b) => formula(b, &x_ref)?,
            None => Formula::parse("delta0 + X^2", &x_ref).map_err(|e| {
                at(
                    0,
                    format!("the default beam δ₀ + X² needs a parameter delta0: {e}"),
                )
            })?,
        };
        let dissipated = raw
            .dissipated_power
            .as_ref()
            .map(|d| formula(d, &names_ref))
            .transpose()?;
        let mut valid = raw
            .valid
            .iter()
            .map(|v| Ok((v.name.clone(), formula(&v.positive, &names_ref)?)))
            .collect::<Result<Vec<_>, DesignError>>()?;
        valid.extend(table_valid);
        let zero = Formula::parse("0", &names_ref).map_err(|e| at(0, e.message))?;
        let mut start = vec![zero; q];
        for (name, v) in &raw.start {
            let k = coordinates
                .iter()
                .position(|c| c == name.get_ref())
                .ok_or_else(|| {
                    at(
                        name.span().start,
                        format!("[start]: no coordinate called '{}'", name.get_ref()),
                    )
                })?;
            let f = match v.get_ref() {
                RawStart::Number(x) => Formula::parse(&format!("{x:e}"), &names_ref)
                    .map_err(|e| at(v.span().start, e.message))?,
                RawStart::Formula(text) => {
                    formula(&Spanned::new(v.span(), text.clone()), &names_ref)?
                }
            };
            if let Some(&i) = f.uses().iter().find(|&&i| i < 2 * q) {
                return Err(at(
                    v.span().start,
                    format!(
                        "a start value may depend on the parameters only, not on the {}",
                        state_word(i, q, &names[i])
                    ),
                ));
            }
            start[k] = f;
        }
        let params_only = |f: &Spanned<String>, what: &str| -> Result<Formula, DesignError> {
            let g = formula(f, &names_ref)?;
            if let Some(&i) = g.uses().iter().find(|&&i| i < 2 * q) {
                return Err(at(
                    f.span().start,
                    format!(
                        "{what} may depend on the parameters only, not on the {}",
                        state_word(i, q, &names[i])
                    ),
                ));
            }
            Ok(g)
        };
        let printed = match &raw.printed {
            None => Printed {
                char_poly: None,
                k_min: None,
                phi_min: None,
            },
            Some(p) => Printed {
                char_poly: p
                    .char_poly
                    .as_ref()
                    .map(|c| {
                        c.iter()
                            .map(|f| params_only(f, "a printed coefficient"))
                            .collect::<Result<Vec<_>, _>>()
                    })
                    .transpose()?,
                k_min: p
                    .k_min
                    .as_ref()
                    .map(|f| params_only(f, "a printed k_min"))
                    .transpose()?,
                phi_min: p
                    .phi_min
                    .as_ref()
                    .map(|f| params_only(f, "a printed phi_min"))
                    .transpose()?,
            },
        };
        // Every coordinate moves some mass.
        for (k, cname) in coordinates.iter().enumerate() {
            if !masses
                .iter()
                .any(|m| m.x.uses().contains(&k) || m.y.uses().contains(&k))
            {
                return Err(at(
                    raw.coordinates[k].span().start,
                    format!("no mass's position depends on the coordinate '{cname}'"),
                ));
            }
        }
        let y = coordinates.iter().position(|c| c == "y").ok_or_else(|| {
            at(
                raw.coordinates[0].span().start,
                "no coordinate called 'y': the beam pushes the sail along y, its position along \
                 the beam, which must be one of the coordinates"
                    .into(),
            )
        })?;
        let units = match &raw.units {
            None => sailstab_model::catalog::Model::Mm,
            Some(u) => sailstab_model::catalog::Model::from_name(u.get_ref()).map_err(|_| {
                at(
                    u.span().start,
                    format!(
                        "units = '{}': the paper's unit systems are mm, ma and simple",
                        u.get_ref()
                    ),
                )
            })?,
        };
        let state_names: Vec<String> = names[..2 * q].iter().map(|n| n.to_string()).collect();
        let param_info = params
            .iter()
            .map(|p| ParamInfo {
                name: p.name.clone().into(),
                symbol: p.symbol.clone().into(),
                range: p.range().into(),
                ratio_of: None,
                unit: p.unit,
            })
            .collect();
        let design = Design {
            state_names,
            name: raw.name.clone(),
            description: raw.description,
            coordinates,
            y,
            units,
            params,
            param_info,
            source: text.to_string(),
            origin: "<design>".into(),
            sites: sites.into_inner(),
            masses,
            mirrors,
            forces,
            generalised,
            beam,
            dissipated,
            valid,
            tables: table_list,
            table_texts,
            start,
            printed,
            route: Route::Compiled,
            unfolded: false,
            compiled: Cache::default(),
        };
        let compiled = Compiled::new(&design).map_err(|e| at(0, e.to_string()))?;
        design.compiled.get_or_init(|| Arc::new(compiled));
        Ok(design)
    }
}
