//! Logins for data servers that want one (Copernicus Marine, ERDDAP and THREDDS behind a
//! login): where they are found, and how they are kept out of every message and file.
//!
//! The first place that gives credentials wins:
//!
//! 1. the URL itself, `https://USER:PASSWORD@host/...` (percent-encoded);
//! 2. the environment: `GLIDEPATH_FETCH_USER` and `GLIDEPATH_FETCH_PASSWORD`, then a bearer
//!    token in `GLIDEPATH_FETCH_TOKEN`, then the Copernicus Marine toolbox's
//!    `COPERNICUSMARINE_SERVICE_USERNAME` and `COPERNICUSMARINE_SERVICE_PASSWORD`;
//! 3. the netrc file (`$NETRC`, or `~/.netrc`): the `machine HOST` entry of the URL's host,
//!    or the `default` entry.
//!
//! A login is sent as HTTP Basic, a token as Bearer. The secret never reaches a message: the
//! [`Debug`] form redacts it, URLs are written through [`without_userinfo`], and errors name
//! the place the credentials came from, not what they are.

use super::FetchError;
use std::path::{Path, PathBuf};

pub const USER_VAR: &str = "GLIDEPATH_FETCH_USER";
pub const PASSWORD_VAR: &str = "GLIDEPATH_FETCH_PASSWORD";
pub const TOKEN_VAR: &str = "GLIDEPATH_FETCH_TOKEN";
pub const COPERNICUS_USER_VAR: &str = "COPERNICUSMARINE_SERVICE_USERNAME";
pub const COPERNICUS_PASSWORD_VAR: &str = "COPERNICUSMARINE_SERVICE_PASSWORD";

/// Where the command line looks for credentials, for the message of a refused request.
pub const WHERE_CREDENTIALS_ARE_READ: &str = "glidepath reads credentials from the URL \
    (https://USER:PASSWORD@host/...), from GLIDEPATH_FETCH_USER and GLIDEPATH_FETCH_PASSWORD \
    (or a bearer token in GLIDEPATH_FETCH_TOKEN, or COPERNICUSMARINE_SERVICE_USERNAME and \
    COPERNICUSMARINE_SERVICE_PASSWORD), then from a `machine HOST login USER password PASSWORD` \
    entry of ~/.netrc (or the file $NETRC names)";

/// Where a login was found.
#[derive(Debug, Clone, PartialEq)]
pub enum CredentialSource {
    Url,
    /// The variables read, e.g. `GLIDEPATH_FETCH_USER/GLIDEPATH_FETCH_PASSWORD`.
    Environment(String),
    /// The netrc file, and whether its `default` entry (rather than the host's) was used.
    Netrc {
        path: PathBuf,
        default_entry: bool,
    },
}

impl std::fmt::Display for CredentialSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Url => f.write_str("the URL"),
            Self::Environment(names) => write!(f, "the environment ({names})"),
            Self::Netrc {
                path,
                default_entry,
            } => write!(
                f,
                "{} ({} entry)",
                path.display(),
                if *default_entry { "default" } else { "machine" }
            ),
        }
    }
}

#[derive(Clone, PartialEq)]
enum Secret {
    Basic { user: String, password: String },
    Bearer { token: String },
}

/// A login (user and password, sent as HTTP Basic) or a bearer token, with where it came from.
/// Its `Debug` form shows the user and the source, never the password or the token.
#[derive(Clone, PartialEq)]
pub struct Credentials {
    secret: Secret,
    source: CredentialSource,
}

impl std::fmt::Debug for Credentials {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut s = f.debug_struct("Credentials");
        match &self.secret {
            Secret::Basic { user, .. } => s.field("user", user).field("password", &"<redacted>"),
            Secret::Bearer { .. } => s.field("token", &"<redacted>"),
        };
        s.field("source", &self.source).finish()
    }
}

impl Credentials {
    pub fn basic(user: &str, password: &str, source: CredentialSource) -> Self {
        Self {
            secret: Secret::Basic {
                user: user.into(),
                password: password.into(),
            },
            source,
        }
    }

    pub fn bearer(token: &str, source: CredentialSource) -> Self {
        Self {
            secret: Secret::Bearer {
                token: token.into(),
            },
            source,
        }
    }

    /// The user of a login (`None` for a token).
    pub fn user(&self) -> Option<&str> {
        match &self.secret {
            Secret::Basic { user, .. } => Some(user),
            Secret::Bearer { .. } => None,
        }
    }

    pub fn source(&self) -> &CredentialSource {
        &self.source
    }

    /// What was sent, for messages: `the login "alice" from the URL`.
    pub fn describe(&self) -> String {
        match &self.secret {
            Secret::Basic { user, .. } => format!("the login \"{user}\" from {}", self.source),
            Secret::Bearer { .. } => format!("the token from {}", self.source),
        }
    }

    /// The request with its `Authorization` header.
    pub(super) fn authorize(
        &self,
        request: reqwest::blocking::RequestBuilder,
    ) -> reqwest::blocking::RequestBuilder {
        match &self.secret {
            Secret::Basic { user, password } => request.basic_auth(user, Some(password)),
            Secret::Bearer { token } => request.bearer_auth(token),
        }
    }
}

/// `url` without the `user:password@` of its authority, for messages, file names and
/// requests. Text that is not a URL loses everything up to the last `@` of what would be its
/// authority, so a malformed URL cannot leak its password either.
pub fn without_userinfo(url: &str) -> String {
    if let Ok(mut parsed) = reqwest::Url::parse(url) {
        if parsed.username().is_empty() && parsed.password().is_none() {
            return url.to_string();
        }
        if parsed.set_username("").is_ok() && parsed.set_password(None).is_ok() {
            return parsed.to_string();
        }
    }
    let Some(scheme_end) = url.find("://").map(|i| i + 3) else {
        return url.to_string();
    };
    let rest = &url[scheme_end..];
    // A password may hold '/', '?' or '#' unencoded: take the authority to the last '@'.
    match rest.rfind('@') {
        Some(at) => format!("{}{}", &url[..scheme_end], &rest[at + 1..]),
        None => url.to_string(),
    }
}

/// The login written in the URL (percent-decoded), if any.
pub fn from_url(url: &str) -> Option<Credentials> {
    let parsed = reqwest::Url::parse(url).ok()?;
    if parsed.username().is_empty() && parsed.password().is_none() {
        return None;
    }
    let decode = |s: &str| {
        percent_encoding::percent_decode_str(s)
            .decode_utf8_lossy()
            .into_owned()
    };
    Some(Credentials::basic(
        &decode(parsed.username()),
        &decode(parsed.password().unwrap_or("")),
        CredentialSource::Url,
    ))
}

/// The credentials of the environment, as `var` reads it. A user without its password (or
/// the reverse) is an error rather than a request sent without it.
pub fn from_environment(
    var: &dyn Fn(&str) -> Option<String>,
) -> Result<Option<Credentials>, FetchError> {
    let get = |name: &str| var(name).filter(|v| !v.is_empty());
    let pair = |user_var: &str, password_var: &str| match (get(user_var), get(password_var)) {
        (Some(user), Some(password)) => Ok(Some(Credentials::basic(
            &user,
            &password,
            CredentialSource::Environment(format!("{user_var}/{password_var}")),
        ))),
        (None, None) => Ok(None),
        (Some(_), None) => Err(FetchError::Refused(format!(
            "{user_var} is set but {password_var} is not: set both, or neither"
        ))),
        (None, Some(_)) => Err(FetchError::Refused(format!(
            "{password_var} is set but {user_var} is not: set both, or neither"
        ))),
    };
    if let Some(found) = pair(USER_VAR, PASSWORD_VAR)? {
        return Ok(Some(found));
    }
    if let Some(token) = get(TOKEN_VAR) {
        return Ok(Some(Credentials::bearer(
            &token,
            CredentialSource::Environment(TOKEN_VAR.into()),
        )));
    }
    pair(COPERNICUS_USER_VAR, COPERNICUS_PASSWORD_VAR)
}

/// One entry of a netrc file: a `machine` (or, with `machine: None`, the `default`) with its
/// login, password and account. `Debug` redacts the password.
#[derive(Clone, PartialEq, Default)]
pub struct NetrcEntry {
    pub machine: Option<String>,
    pub login: Option<String>,
    password: Option<String>,
    pub account: Option<String>,
}

impl std::fmt::Debug for NetrcEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NetrcEntry")
            .field("machine", &self.machine)
            .field("login", &self.login)
            .field("password", &self.password.as_ref().map(|_| "<redacted>"))
            .field("account", &self.account)
            .finish()
    }
}

impl NetrcEntry {
    pub fn password(&self) -> Option<&str> {
        self.password.as_deref()
    }
}

/// A netrc file, parsed as ftp and curl read it: whitespace-separated tokens on any number of
/// lines, `macdef NAME` followed by lines up to an empty one skipped, unknown tokens ignored.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Netrc {
    pub entries: Vec<NetrcEntry>,
}

impl Netrc {
    pub fn parse(text: &str) -> Netrc {
        let mut entries: Vec<NetrcEntry> = Vec::new();
        let mut in_macro = false;
        // The keyword whose value is the next token.
        let mut pending: Option<String> = None;
        for line in text.lines() {
            if in_macro {
                in_macro = !line.trim().is_empty();
                continue;
            }
            for token in line.split_whitespace() {
                if let Some(keyword) = pending.take() {
                    let value = Some(token.to_string());
                    match (keyword.as_str(), entries.last_mut()) {
                        ("machine", _) => entries.push(NetrcEntry {
                            machine: value,
                            ..NetrcEntry::default()
                        }),
                        ("login", Some(e)) => e.login = value,
                        ("password", Some(e)) => e.password = value,
                        ("account", Some(e)) => e.account = value,
                        _ => {}
                    }
                    continue;
                }
                match token {
                    "default" => entries.push(NetrcEntry::default()),
                    "macdef" => {
                        // The macro's name ends the line; its body runs to an empty line.
                        in_macro = true;
                        break;
                    }
                    "machine" | "login" | "password" | "account" => {
                        pending = Some(token.to_string());
                    }
                    _ => {}
                }
            }
        }
        Netrc { entries }
    }

    /// The entry of `host` (case-insensitive), or else the `default` entry.
    pub fn entry_for(&self, host: &str) -> Option<&NetrcEntry> {
        let named = self.entries.iter().find(|e| {
            e.machine
                .as_deref()
                .is_some_and(|m| m.eq_ignore_ascii_case(host))
        });
        named.or_else(|| self.entries.iter().find(|e| e.machine.is_none()))
    }
}

/// The netrc file to read: `$NETRC`, or `$HOME/.netrc`.
pub fn netrc_path(var: &dyn Fn(&str) -> Option<String>) -> Option<PathBuf> {
    if let Some(p) = var("NETRC").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    var("HOME")
        .filter(|h| !h.is_empty())
        .map(|h| Path::new(&h).join(".netrc"))
}

/// Credentials found for a URL, with the warnings (a netrc others can read) to show the user.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Found {
    pub credentials: Option<Credentials>,
    pub warnings: Vec<String>,
}

/// The credentials for `url` in the order of the module's documentation, the environment read
/// through `var` (`std::env::var` for the command line). Reads the netrc file; a missing one
/// is no error.
pub fn find_credentials_with(
    url: &str,
    var: &dyn Fn(&str) -> Option<String>,
) -> Result<Found, FetchError> {
    if let Some(c) = from_url(url) {
        return Ok(Found {
            credentials: Some(c),
            warnings: Vec::new(),
        });
    }
    if let Some(c) = from_environment(var)? {
        return Ok(Found {
            credentials: Some(c),
            warnings: Vec::new(),
        });
    }
    let host = reqwest::Url::parse(url)
        .ok()
        .and_then(|u| u.host_str().map(str::to_string))
        .unwrap_or_default();
    let Some(path) = netrc_path(var) else {
        return Ok(Found::default());
    };
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(Found::default());
    };
    let mut warnings = Vec::new();
    let netrc = Netrc::parse(&text);
    let entry = netrc.entry_for(&host);
    let credentials = entry.and_then(|e| {
        let (user, password) = (e.login.as_deref()?, e.password()?);
        Some(Credentials::basic(
            user,
            password,
            CredentialSource::Netrc {
                path: path.clone(),
                default_entry: e.machine.is_none(),
            },
        ))
    });
    if credentials.is_some() {
        warnings.extend(readable_by_others(&path));
    } else if entry.is_some() {
        warnings.push(format!(
            "{}: the entry for {host} has no login and password, so none is sent",
            path.display()
        ));
    }
    Ok(Found {
        credentials,
        warnings,
    })
}

/// [`find_credentials_with`] the process's environment.
pub fn find_credentials(url: &str) -> Result<Found, FetchError> {
    find_credentials_with(url, &|name| std::env::var(name).ok())
}

/// The warning curl and ftp give for a netrc that group or others can read.
fn readable_by_others(path: &Path) -> Option<String> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path).ok()?.permissions().mode() & 0o777;
        (mode & 0o077 != 0).then(|| {
            format!(
                "warning: {} holds passwords and can be read by others (mode {mode:o}): \
                 `chmod 600 {}`; it is used anyway",
                path.display(),
                path.display()
            )
        })
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> + use<> {
        let owned: Vec<(String, String)> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |name| {
            owned
                .iter()
                .find(|(k, _)| k == name)
                .map(|(_, v)| v.clone())
        }
    }

    #[test]
    fn netrc_entries_span_lines_and_fall_back_to_default() {
        let text = "machine a.example.org\n  login alice\n  password s3cret\n\
                    machine b.example.org login bob password hunter2 account x\n\
                    default login anon password guest\n";
        let n = Netrc::parse(text);
        let a = n.entry_for("A.example.org").unwrap();
        assert_eq!(
            (a.login.as_deref(), a.password()),
            (Some("alice"), Some("s3cret"))
        );
        let b = n.entry_for("b.example.org").unwrap();
        assert_eq!(
            (b.login.as_deref(), b.password(), b.account.as_deref()),
            (Some("bob"), Some("hunter2"), Some("x"))
        );
        let other = n.entry_for("c.example.org").unwrap();
        assert_eq!(
            (other.machine.as_deref(), other.password()),
            (None, Some("guest"))
        );
    }

    #[test]
    fn netrc_macros_are_skipped_and_a_missing_machine_is_none() {
        let text = "macdef init\nmachine evil.example.org login mallory password nope\ncd /pub\n\n\
                    machine c.example.org login carol password pw\n";
        let n = Netrc::parse(text);
        assert!(n.entry_for("evil.example.org").is_none(), "{n:?}");
        assert_eq!(
            n.entry_for("c.example.org").unwrap().login.as_deref(),
            Some("carol")
        );
        assert!(n.entry_for("d.example.org").is_none(), "no default entry");
        assert!(!format!("{n:?}").contains("pw\""), "{n:?}");
    }

    #[test]
    fn the_url_wins_over_the_environment_which_wins_over_netrc() {
        let dir = tempfile::tempdir().unwrap();
        let netrc = dir.path().join("netrc");
        std::fs::write(&netrc, "machine h.example.org login n password fromnetrc\n").unwrap();
        let netrc_s = netrc.to_str().unwrap();
        let env = vars(&[
            (USER_VAR, "e"),
            (PASSWORD_VAR, "fromenv"),
            ("NETRC", netrc_s),
        ]);
        let found = |url: &str, env: &dyn Fn(&str) -> Option<String>| {
            find_credentials_with(url, env)
                .unwrap()
                .credentials
                .unwrap()
        };
        let c = found("https://u:p%40ss@h.example.org/x", &env);
        assert_eq!((c.user(), c.source()), (Some("u"), &CredentialSource::Url));
        assert!(matches!(&c.secret, Secret::Basic { password, .. } if password == "p@ss"));
        let c = found("https://h.example.org/x", &env);
        assert_eq!(c.user(), Some("e"));
        let c = found("https://h.example.org/x", &vars(&[("NETRC", netrc_s)]));
        assert_eq!(c.user(), Some("n"));
        assert!(matches!(
            c.source(),
            CredentialSource::Netrc {
                default_entry: false,
                ..
            }
        ));
        let none =
            find_credentials_with("https://other.example.org/x", &vars(&[("NETRC", netrc_s)]));
        assert_eq!(none.unwrap().credentials, None);
        let token = found("https://h.example.org/x", &vars(&[(TOKEN_VAR, "tok")]));
        assert!(token.user().is_none() && token.describe().contains(TOKEN_VAR));
        let cmems = vars(&[(COPERNICUS_USER_VAR, "cm"), (COPERNICUS_PASSWORD_VAR, "x")]);
        assert_eq!(found("https://h.example.org/x", &cmems).user(), Some("cm"));
        let half = find_credentials_with("https://h.example.org/x", &vars(&[(USER_VAR, "e")]));
        assert!(half.unwrap_err().to_string().contains(PASSWORD_VAR));
    }

    #[test]
    fn secrets_stay_out_of_debug_and_urls() {
        let c = Credentials::basic("alice", "s3cret", CredentialSource::Url);
        let t = Credentials::bearer("t0ken", CredentialSource::Url);
        for text in [
            format!("{c:?}"),
            format!("{t:?}"),
            c.describe(),
            t.describe(),
        ] {
            assert!(
                !text.contains("s3cret") && !text.contains("t0ken"),
                "{text}"
            );
        }
        assert!(format!("{c:?}").contains("alice"));
        for (url, clean) in [
            ("https://alice:s3cret@h.org/a?b=1", "https://h.org/a?b=1"),
            ("https://alice@h.org/a", "https://h.org/a"),
            ("https://h.org/a@b", "https://h.org/a@b"),
            (
                "https://alice:s3/cr?et@h.org:99999/x",
                "https://h.org:99999/x",
            ),
        ] {
            assert_eq!(without_userinfo(url), clean, "{url}");
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_netrc_others_can_read_is_used_with_a_warning() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(".netrc");
        std::fs::write(&path, "default login d password p\n").unwrap();
        let home = dir.path().to_str().unwrap();
        for (mode, warned) in [(0o644, true), (0o600, false)] {
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(mode)).unwrap();
            let found = find_credentials_with("https://x.org/", &vars(&[("HOME", home)])).unwrap();
            assert_eq!(found.credentials.unwrap().user(), Some("d"));
            assert_eq!(
                found.warnings.len(),
                usize::from(warned),
                "{:?}",
                found.warnings
            );
        }
    }
}
