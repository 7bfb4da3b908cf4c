//! The three DAP2 answers a subset is planned from, as ERDDAP griddap, THREDDS and Hyrax write
//! them: the DDS (`.dds`: each array's dimensions, in order), the DAS (`.das`: attributes, for
//! the roles of the dimensions and the time units) and the ASCII form of 1-D arrays (`.ascii`,
//! `.asc`: the coordinate values). Pure parsing, no I/O.

use super::SubsetError;
use std::collections::BTreeMap;

/// One array the DDS declares: its name and its dimensions (name, length) in storage order.
/// `in_grid` is true for the array of a DAP2 `Grid`, whose maps (coordinates) a server sends
/// with it.
#[derive(Debug, Clone, PartialEq)]
pub struct DdsArray {
    pub name: String,
    pub dims: Vec<(String, usize)>,
    pub in_grid: bool,
}

/// The attributes of a DAS by variable (innermost container) and attribute name, values as
/// written with the quotes of strings removed.
pub type Das = BTreeMap<String, BTreeMap<String, String>>;

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Word(String),
    Quoted(String),
    Punct(char),
}

/// Words, quoted strings (with `\"` escapes) and the punctuation DAP2 uses.
fn tokens(text: &str) -> Vec<Token> {
    const PUNCT: &str = "{}[];:=,";
    let mut out = Vec::new();
    let mut chars = text.chars().peekable();
    while let Some(&c) = chars.peek() {
        if c.is_whitespace() {
            chars.next();
        } else if c == '"' {
            chars.next();
            let mut s = String::new();
            while let Some(c) = chars.next() {
                match c {
                    '\\' => s.extend(chars.next()),
                    '"' => break,
                    c => s.push(c),
                }
            }
            out.push(Token::Quoted(s));
        } else if PUNCT.contains(c) {
            chars.next();
            out.push(Token::Punct(c));
        } else {
            let mut s = String::new();
            while let Some(&c) = chars.peek() {
                if c.is_whitespace() || c == '"' || PUNCT.contains(c) {
                    break;
                }
                s.push(c);
                chars.next();
            }
            out.push(Token::Word(s));
        }
    }
    out
}

fn word(t: Option<&Token>) -> Option<&str> {
    match t {
        Some(Token::Word(w)) => Some(w),
        _ => None,
    }
}

/// The arrays of a DDS: top-level arrays and each Grid's array (not its maps, which repeat the
/// coordinates); members of Structures and Sequences are left out.
pub fn parse_dds(text: &str) -> Result<Vec<DdsArray>, SubsetError> {
    let t = tokens(text);
    let bad = |what: &str| SubsetError(format!("the dataset's DDS is not DAP2: {what}"));
    if !word(t.first()).is_some_and(|w| w.eq_ignore_ascii_case("dataset")) {
        return Err(bad("it does not start with `Dataset {`"));
    }
    let mut arrays = Vec::new();
    // Open containers (lower-case kind) and, in a Grid, whether its maps have begun.
    let mut stack: Vec<String> = Vec::new();
    let mut in_maps = false;
    let mut i = 0;
    while i < t.len() {
        match (&t[i], t.get(i + 1)) {
            (Token::Word(kind), Some(Token::Punct('{'))) => {
                stack.push(kind.to_ascii_lowercase());
                in_maps = false;
                i += 2;
            }
            (Token::Punct('}'), _) => {
                stack.pop();
                in_maps = false;
                // `} name;`
                i += 1;
                while i < t.len() && t[i] != Token::Punct(';') {
                    i += 1;
                }
                i += 1;
            }
            (Token::Word(w), Some(Token::Punct(':'))) => {
                in_maps = w.eq_ignore_ascii_case("maps");
                i += 2;
            }
            (Token::Word(_type), Some(Token::Word(name))) => {
                let name = name.clone();
                let mut dims = Vec::new();
                i += 2;
                while t.get(i) == Some(&Token::Punct('[')) {
                    let close = (i..t.len())
                        .find(|&k| t[k] == Token::Punct(']'))
                        .ok_or_else(|| bad(&format!("`{name}` has an unclosed `[`")))?;
                    let inner = &t[i + 1..close];
                    let (dim, len) = match inner {
                        [Token::Word(d), Token::Punct('='), Token::Word(n)] => (d.clone(), n),
                        [Token::Word(n)] => (format!("{name}_{}", dims.len()), n),
                        _ => return Err(bad(&format!("a dimension of `{name}` is unreadable"))),
                    };
                    let len: usize = len
                        .parse()
                        .map_err(|_| bad(&format!("`{name}` has a dimension of length `{len}`")))?;
                    dims.push((dim, len));
                    i = close + 1;
                }
                if t.get(i) == Some(&Token::Punct(';')) {
                    i += 1;
                }
                let top_level = stack.len() == 1;
                let grid_array = stack.len() == 2 && stack[1] == "grid" && !in_maps;
                if top_level || grid_array {
                    arrays.push(DdsArray {
                        name,
                        dims,
                        in_grid: grid_array,
                    });
                }
            }
            _ => i += 1,
        }
    }
    Ok(arrays)
}

/// The attributes of a DAS. Containers may nest (Hyrax nests a Grid's maps in the Grid's
/// container); each attribute belongs to its innermost container.
pub fn parse_das(text: &str) -> Das {
    let t = tokens(text);
    let mut das = Das::new();
    let mut stack: Vec<String> = Vec::new();
    let mut i = 0;
    while i < t.len() {
        match (&t[i], t.get(i + 1), t.get(i + 2)) {
            (Token::Word(name) | Token::Quoted(name), Some(Token::Punct('{')), _) => {
                stack.push(name.clone());
                i += 2;
            }
            (Token::Punct('}'), ..) => {
                stack.pop();
                i += 1;
            }
            (Token::Word(_type), Some(Token::Word(attr)), Some(_)) => {
                let attr = attr.clone();
                let mut values = Vec::new();
                i += 2;
                while i < t.len() && t[i] != Token::Punct(';') && t[i] != Token::Punct('}') {
                    match &t[i] {
                        Token::Word(v) | Token::Quoted(v) => values.push(v.clone()),
                        Token::Punct(_) => {}
                    }
                    i += 1;
                }
                if t.get(i) == Some(&Token::Punct(';')) {
                    i += 1;
                }
                if let Some(var) = stack.last() {
                    das.entry(var.clone())
                        .or_default()
                        .insert(attr, values.join(", "));
                }
            }
            _ => i += 1,
        }
    }
    das
}

/// The 1-D arrays of an ASCII answer by name, in the layouts servers use: THREDDS and ERDDAP
/// (`name[n]` on a line, the values on the next) and Hyrax (`name, v0, v1, ...`), after the DDS
/// they may repeat above a line of dashes. A name of the form `grid.map` is the map's.
pub fn parse_ascii(text: &str) -> Result<BTreeMap<String, Vec<f64>>, SubsetError> {
    let body = match text.rfind("\n---") {
        Some(k) => &text[k + 4..],
        None => text,
    };
    let body = body.trim_start_matches('-');
    let mut arrays: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut current: Option<String> = None;
    for token in body
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
    {
        if let Ok(v) = token.parse::<f64>() {
            let Some(name) = &current else {
                return Err(SubsetError(format!(
                    "the coordinates answer has a value ({token}) before any name"
                )));
            };
            arrays.entry(name.clone()).or_default().push(v);
        } else if token.starts_with('[') {
            // An index (`[0]`) of a multi-dimensional array: not a coordinate's.
        } else if token.eq_ignore_ascii_case("dataset:") {
            current = None;
        } else {
            let name = token.split('[').next().unwrap_or(token);
            let name = name.rsplit('.').next().unwrap_or(name);
            current = Some(name.to_string());
            arrays.entry(name.to_string()).or_default();
        }
    }
    arrays.retain(|_, v| !v.is_empty());
    Ok(arrays)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dds_gives_arrays_and_grids_without_their_maps() {
        let erddap = "Dataset {\n  Float64 time[time = 3];\n  Float32 latitude[latitude = 4];\n  \
            GRID {\n    ARRAY:\n      Float32 uo[time = 3][depth = 2][latitude = 4][longitude = 5];\n    \
            MAPS:\n      Float64 time[time = 3];\n      Float64 depth[depth = 2];\n      \
            Float32 latitude[latitude = 4];\n      Float32 longitude[longitude = 5];\n  } uo;\n  \
            Structure {\n    Int32 inner[n = 2];\n  } s;\n  Int32 crs;\n} med;\n";
        let a = parse_dds(erddap).unwrap();
        let names: Vec<&str> = a.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(names, ["time", "latitude", "uo", "crs"]);
        let uo = &a[2];
        assert!(uo.in_grid && !a[1].in_grid);
        let dims: Vec<(&str, usize)> = uo.dims.iter().map(|(d, n)| (d.as_str(), *n)).collect();
        assert_eq!(
            dims,
            [("time", 3), ("depth", 2), ("latitude", 4), ("longitude", 5)]
        );
        assert!(a[3].dims.is_empty());
        assert!(parse_dds("<html>login</html>").is_err());
    }

    #[test]
    fn a_das_gives_attributes_of_the_innermost_container() {
        let das = "Attributes {\n  time {\n    String units \"days since 1950-01-01 00:00:00\";\n    \
            String calendar \"noleap\";\n    Float64 actual_range 1.0, 2.0;\n  }\n  uo {\n    \
            String long_name \"Eastward \\\"current\\\" {x}\";\n    lat {\n      String units \
            \"degrees_north\";\n    }\n  }\n}\n";
        let d = parse_das(das);
        assert_eq!(d["time"]["units"], "days since 1950-01-01 00:00:00");
        assert_eq!(d["time"]["calendar"], "noleap");
        assert_eq!(d["time"]["actual_range"], "1.0, 2.0");
        assert_eq!(d["uo"]["long_name"], "Eastward \"current\" {x}");
        assert_eq!(d["lat"]["units"], "degrees_north");
    }

    #[test]
    fn ascii_answers_of_each_server_layout_are_read() {
        let thredds = "Dataset {\n    Float32 lat[lat = 3];\n} x.nc;\n\
            ---------------------------------------------\nlat[3]\n42.0, 42.5, 43.0\n\n\
            time[2]\n1.7E9, 1.7000864E9\n";
        let a = parse_ascii(thredds).unwrap();
        assert_eq!(a["lat"], [42.0, 42.5, 43.0]);
        assert_eq!(a["time"], [1.7e9, 1.700_086_4e9]);
        assert!(
            !a.contains_key("Float32"),
            "the DDS above the dashes is not data"
        );
        let hyrax = "Dataset: x.nc\nuo.lon, 7, 7.5, 8\nlat, -1.5, NaN\n";
        let h = parse_ascii(hyrax).unwrap();
        assert_eq!(h["lon"], [7.0, 7.5, 8.0]);
        assert_eq!(h["lat"].len(), 2);
        assert!(parse_ascii("---\n1, 2\n").is_err());
    }
}
