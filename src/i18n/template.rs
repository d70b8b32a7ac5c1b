//! Message templates: a sentence with named placeholders for what varies (pure).
//!
//! `must be between {lo} and {hi}, got {value}` matches the message `must be between 0
//! and 10, got 12` with `lo = 0`, `hi = 10`, `value = 12`; the same bindings fill the
//! translation. A placeholder stands for one non-empty stretch of the message; two
//! placeholders may not touch (nothing would tell where one ends). A name may appear
//! twice, and then binds the same text both times. `{{` and `}}` are literal braces.
//!
//! A translation may choose its words by a placeholder's value, so that no sentence is
//! assembled from translated fragments: `{status|queued:está na fila|running:está em
//! execução}` writes the words given for the value bound to `status`, and fills nothing
//! when the value is none of those listed.

use std::collections::BTreeSet;

/// One piece of a template.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Segment {
    /// Text that must be there as it is.
    Literal(String),
    /// A named stretch of the message, filled back as it is or, with `choices`, by the
    /// words given for its value.
    Placeholder {
        name: String,
        choices: Vec<(String, String)>,
    },
}

/// A parsed template.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Template {
    segments: Vec<Segment>,
}

/// Why a template cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TemplateError {
    #[error("unclosed `{{` at byte {0}")]
    Unclosed(usize),
    #[error("a lone `}}` at byte {0} (write `}}}}` for a brace)")]
    LoneBrace(usize),
    #[error("an empty or malformed placeholder at byte {0}")]
    BadPlaceholder(usize),
    #[error("placeholders `{0}` and `{1}` touch: nothing tells where one ends")]
    Adjacent(String, String),
}

/// The values a message binds to the placeholders of a template (name, value), in order
/// of appearance.
pub type Bindings<'a> = Vec<(&'a str, &'a str)>;

impl Template {
    /// Parses a template.
    ///
    /// # Errors
    /// Unbalanced braces, an empty name, or two placeholders side by side.
    pub fn parse(text: &str) -> Result<Self, TemplateError> {
        let mut segments: Vec<Segment> = Vec::new();
        let mut literal = String::new();
        let mut rest = text;
        let mut at = 0;
        while let Some(c) = rest.chars().next() {
            if let Some(tail) = rest.strip_prefix("{{") {
                literal.push('{');
                (rest, at) = (tail, at + 2);
            } else if let Some(tail) = rest.strip_prefix("}}") {
                literal.push('}');
                (rest, at) = (tail, at + 2);
            } else if c == '}' {
                return Err(TemplateError::LoneBrace(at));
            } else if c == '{' {
                let end = rest.find('}').ok_or(TemplateError::Unclosed(at))?;
                let placeholder = parse_placeholder(&rest[1..end], at)?;
                if !literal.is_empty() {
                    segments.push(Segment::Literal(std::mem::take(&mut literal)));
                }
                if let (
                    Some(Segment::Placeholder { name: before, .. }),
                    Segment::Placeholder { name, .. },
                ) = (segments.last(), &placeholder)
                {
                    return Err(TemplateError::Adjacent(before.clone(), name.clone()));
                }
                segments.push(placeholder);
                (rest, at) = (&rest[end + 1..], at + end + 1);
            } else {
                literal.push(c);
                (rest, at) = (&rest[c.len_utf8()..], at + c.len_utf8());
            }
        }
        if !literal.is_empty() {
            segments.push(Segment::Literal(literal));
        }
        Ok(Self { segments })
    }

    /// The names of the placeholders.
    #[must_use]
    pub fn names(&self) -> BTreeSet<&str> {
        self.placeholders().map(|(name, _)| name).collect()
    }

    /// Whether some placeholder chooses its words by its value.
    #[must_use]
    pub fn has_choices(&self) -> bool {
        self.placeholders().any(|(_, choices)| !choices.is_empty())
    }

    /// The values listed by the choices of placeholder `name` (empty when it has none).
    #[must_use]
    pub fn choice_keys(&self, name: &str) -> Vec<&str> {
        self.placeholders()
            .filter(|(n, _)| *n == name)
            .flat_map(|(_, choices)| choices.iter().map(|(key, _)| key.as_str()))
            .collect()
    }

    fn placeholders(&self) -> impl Iterator<Item = (&str, &[(String, String)])> {
        self.segments.iter().filter_map(|s| match s {
            Segment::Placeholder { name, choices } => Some((name.as_str(), choices.as_slice())),
            Segment::Literal(_) => None,
        })
    }

    /// How many characters of a message the template fixes: of two templates matching
    /// one message, the one fixing more is the more specific.
    #[must_use]
    pub fn literal_chars(&self) -> usize {
        self.segments
            .iter()
            .map(|s| match s {
                Segment::Literal(text) => text.chars().count(),
                Segment::Placeholder { .. } => 0,
            })
            .sum()
    }

    /// The values `message` binds to the placeholders, if it is an instance of this
    /// template (the first way it is, placeholders taking as little as they can).
    #[must_use]
    pub fn matches<'a>(&'a self, message: &'a str) -> Option<Bindings<'a>> {
        let mut bindings = Vec::new();
        match_from(&self.segments, message, &mut bindings).then_some(bindings)
    }

    /// The text with each placeholder filled from `bindings`; `None` when a placeholder
    /// is unbound or its value is none of its choices.
    #[must_use]
    pub fn fill(&self, bindings: &Bindings<'_>) -> Option<String> {
        let mut out = String::new();
        for segment in &self.segments {
            match segment {
                Segment::Literal(text) => out.push_str(text),
                Segment::Placeholder { name, choices } => {
                    let value = bindings.iter().find(|(n, _)| n == name)?.1;
                    if choices.is_empty() {
                        out.push_str(value);
                    } else {
                        let (_, words) = choices.iter().find(|(key, _)| key == value)?;
                        out.push_str(words);
                    }
                }
            }
        }
        Some(out)
    }
}

/// `name` or `name|key:words|key:words`, the inside of a placeholder at byte `at`.
fn parse_placeholder(inside: &str, at: usize) -> Result<Segment, TemplateError> {
    let bad = || TemplateError::BadPlaceholder(at);
    let mut parts = inside.split('|');
    let name = parts.next().unwrap_or("").trim();
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(bad());
    }
    let choices = parts
        .map(|choice| {
            let (key, words) = choice.split_once(':').ok_or_else(bad)?;
            if key.is_empty() {
                return Err(bad());
            }
            Ok((key.to_string(), words.to_string()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Segment::Placeholder {
        name: name.to_string(),
        choices,
    })
}

/// Binds `name` to `value`, or checks a name bound before binds the same text.
fn bind<'m>(name: &'m str, value: &'m str, bindings: &mut Bindings<'m>) -> Option<bool> {
    match bindings.iter().find(|(n, _)| *n == name) {
        Some((_, earlier)) => (*earlier == value).then_some(false),
        None => {
            bindings.push((name, value));
            Some(true)
        }
    }
}

fn match_from<'m>(segments: &'m [Segment], text: &'m str, bindings: &mut Bindings<'m>) -> bool {
    match segments {
        [] => text.is_empty(),
        [Segment::Literal(literal), rest @ ..] => text
            .strip_prefix(literal.as_str())
            .is_some_and(|tail| match_from(rest, tail, bindings)),
        [Segment::Placeholder { name, .. }, rest @ ..] => {
            let ends: Vec<usize> = match rest.first() {
                None => vec![text.len()],
                Some(Segment::Literal(next)) => text
                    .char_indices()
                    .map(|(i, _)| i)
                    .filter(|i| text[*i..].starts_with(next.as_str()))
                    .collect(),
                // Parsing refuses touching placeholders.
                Some(Segment::Placeholder { .. }) => Vec::new(),
            };
            for end in ends.into_iter().filter(|end| *end > 0) {
                let Some(new) = bind(name, &text[..end], bindings) else {
                    continue;
                };
                if match_from(rest, &text[end..], bindings) {
                    return true;
                }
                if new {
                    bindings.pop();
                }
            }
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(text: &str) -> Template {
        Template::parse(text).expect("a template")
    }

    #[test]
    fn a_message_binds_each_placeholder() {
        let template = t("must be between {lo} and {hi}, got {value}");
        assert_eq!(
            template.matches("must be between 0 and 10, got 12"),
            Some(vec![("lo", "0"), ("hi", "10"), ("value", "12")])
        );
        assert_eq!(template.matches("must be between 0 and 10"), None);
        assert_eq!(template.matches("must be between  and 10, got 1"), None);
        assert_eq!(
            template.literal_chars(),
            "must be between  and , got ".len()
        );
    }

    #[test]
    fn placeholders_take_as_little_as_they_can_but_the_whole_must_match() {
        let template = t("`{a}` and `{b}`");
        assert_eq!(
            template.matches("`x` and `y` and `z`"),
            Some(vec![("a", "x"), ("b", "y` and `z")])
        );
        // The first literal occurrence would leave the rest unmatched: it backtracks.
        let template = t("{a}: done");
        assert_eq!(template.matches("x: y: done"), Some(vec![("a", "x: y")]));
    }

    #[test]
    fn a_repeated_name_binds_the_same_text() {
        let template = t("{u} here, {u} there");
        assert_eq!(template.matches("m here, m there"), Some(vec![("u", "m")]));
        assert_eq!(template.matches("m here, cm there"), None);
    }

    #[test]
    fn choices_pick_words_by_value_and_fill_nothing_for_others() {
        let en = t("the run is {status}");
        let pt = t("o ensaio {status|queued:está na fila|failed:falhou}");
        assert_eq!(pt.names(), en.names());
        assert_eq!(pt.choice_keys("status"), ["queued", "failed"]);
        let fill = |message| en.matches(message).and_then(|b| pt.fill(&b));
        assert_eq!(
            fill("the run is failed").as_deref(),
            Some("o ensaio falhou")
        );
        assert_eq!(fill("the run is running"), None);
    }

    #[test]
    fn braces_are_escaped_by_doubling() {
        let template = t("give `initial` a value (e.g. {{\"z_s\": {v}}})");
        assert_eq!(
            template.matches("give `initial` a value (e.g. {\"z_s\": 0.01})"),
            Some(vec![("v", "0.01")])
        );
    }

    #[test]
    fn malformed_templates_are_refused() {
        assert!(matches!(
            Template::parse("a {b"),
            Err(TemplateError::Unclosed(2))
        ));
        assert!(matches!(
            Template::parse("a } b"),
            Err(TemplateError::LoneBrace(2))
        ));
        assert!(matches!(
            Template::parse("{}"),
            Err(TemplateError::BadPlaceholder(0))
        ));
        assert!(matches!(
            Template::parse("{a b}"),
            Err(TemplateError::BadPlaceholder(0))
        ));
        assert!(matches!(
            Template::parse("{a|b}"),
            Err(TemplateError::BadPlaceholder(0))
        ));
        assert!(matches!(
            Template::parse("{a}{b}"),
            Err(TemplateError::Adjacent(..))
        ));
    }
}
