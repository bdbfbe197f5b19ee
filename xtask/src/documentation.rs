//! `documentation/index.html` of an FMU: the model's description, its equations (given
//! by the model crate) and a table of every variable, generated from the variable table
//! so it cannot drift from the interface.

use fmi2_slave::{Model, Variables};

/// Escapes text for HTML element content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The page for model `M`; `equations_html` is inserted as is (trusted HTML from the
/// model crate).
pub fn index_html<M: Model>(equations_html: &str) -> String {
    let info = M::info();
    let defaults = M::Variables::default();
    let mut rows = String::new();
    for v in M::Variables::table().variables() {
        let start = if v.has_start {
            v.get(&defaults).to_string()
        } else {
            String::new()
        };
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&v.name),
            v.vr,
            v.var_type.name(),
            v.causality.name(),
            v.variability.name(),
            escape(&start),
            escape(v.unit.unwrap_or("")),
            escape(&v.description)
        ));
    }
    let de = info.default_experiment;
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{name}</title>\n<style>\n\
         body {{ font-family: sans-serif; max-width: 60em; margin: 2em auto; }}\n\
         table {{ border-collapse: collapse; }}\n\
         td, th {{ border: 1px solid #bbb; padding: 0.2em 0.5em; vertical-align: top; }}\n\
         pre {{ background: #f4f4f4; padding: 0.5em; }}\n\
         </style>\n</head>\n<body>\n\
         <h1>{name}</h1>\n<p>{description}</p>\n\
         <p>FMI 2.0 co-simulation, <code>modelIdentifier</code> <code>{id}</code>, \
         version {version}, GUID <code>{guid}</code>. Default experiment: {start} s to \
         {stop} s, communication step {step} s.</p>\n\
         <h2>Equations</h2>\n{equations}\n\
         <h2>Variables</h2>\n<table>\n<tr><th>name</th><th>value reference</th>\
         <th>type</th><th>causality</th><th>variability</th><th>start</th><th>unit</th>\
         <th>description</th></tr>\n{rows}</table>\n</body>\n</html>\n",
        name = escape(info.model_name),
        description = escape(info.description),
        id = escape(info.model_identifier),
        version = escape(info.version),
        guid = escape(&fmi2_slave::guid::<M>()),
        start = de.start_time,
        stop = de.stop_time,
        step = de.step_size,
        equations = equations_html,
        rows = rows,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup() {
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }

    #[test]
    fn controller_page_lists_every_variable_and_the_law() {
        let page =
            index_html::<controller_model::ControllerFmu>(controller_model::fmu::EQUATIONS_HTML);
        let table = controller_model::ControllerVars::table();
        for v in table.variables() {
            assert!(
                page.contains(&format!("<code>{}</code>", escape(&v.name))),
                "{} missing",
                v.name
            );
        }
        assert!(page.contains("tau_robot = m l^2 theta_d''"));
    }
}
