//! The languages problem details are written in, and the choice among them from an
//! `Accept-Language` value (RFC 9110 §12.5.4) (pure).
//!
//! Each language range of the value has a quality (`q`, 1 by default, 0 meaning "not
//! this one"). Any Portuguese range (`pt`, `pt-BR`, `pt-PT`, …) stands for Brazilian
//! Portuguese and any English one for English, as on the pages; `*` stands for English.
//! The supported language of the highest quality wins, the earlier range on a tie;
//! without one (no header, only other languages, a malformed value) the answer is English.

/// A language of the problem details.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Language {
    /// The language the server writes its messages in.
    #[default]
    En,
    /// Brazilian Portuguese, from the catalogue.
    PtBr,
}

impl Language {
    pub const ALL: [Self; 2] = [Self::En, Self::PtBr];

    /// The language tag (BCP 47), as in `Content-Language`.
    #[must_use]
    pub fn tag(self) -> &'static str {
        match self {
            Self::En => "en",
            Self::PtBr => "pt-BR",
        }
    }

    /// The language a language range of `Accept-Language` stands for, if supported.
    fn of_range(range: &str) -> Option<Self> {
        let primary = range.split('-').next().unwrap_or("");
        if primary.eq_ignore_ascii_case("pt") {
            Some(Self::PtBr)
        } else if primary.eq_ignore_ascii_case("en") || range == "*" {
            Some(Self::En)
        } else {
            None
        }
    }

    /// The language to answer in for an `Accept-Language` value.
    #[must_use]
    pub fn negotiate(accept_language: &str) -> Self {
        let mut best: Option<(u16, Self)> = None;
        for item in accept_language.split(',') {
            let Some((range, quality)) = parse_item(item) else {
                continue;
            };
            let Some(language) = Self::of_range(range) else {
                continue;
            };
            if quality > 0 && best.is_none_or(|(q, _)| quality > q) {
                best = Some((quality, language));
            }
        }
        best.map_or(Self::En, |(_, language)| language)
    }
}

/// One `range;q=0.8` item: the range and its quality in thousandths; `None` when the
/// item is empty or malformed.
fn parse_item(item: &str) -> Option<(&str, u16)> {
    let mut parts = item.split(';');
    let range = parts.next()?.trim();
    let well_formed = !range.is_empty()
        && (range == "*"
            || range.split('-').all(|sub| {
                (1..=8).contains(&sub.len()) && sub.bytes().all(|b| b.is_ascii_alphanumeric())
            }));
    if !well_formed {
        return None;
    }
    let mut quality = 1000;
    for parameter in parts {
        let (key, value) = parameter.split_once('=')?;
        if key.trim().eq_ignore_ascii_case("q") {
            quality = parse_quality(value.trim())?;
        }
    }
    Some((range, quality))
}

/// A quality value (`0`, `0.5`, `1.000`; at most three decimals) in thousandths.
fn parse_quality(text: &str) -> Option<u16> {
    let (whole, fraction) = text.split_once('.').unwrap_or((text, ""));
    if fraction.len() > 3 || !fraction.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let thousandths = format!("{fraction:0<3}").parse::<u16>().ok()?;
    match whole {
        "0" => Some(thousandths),
        "1" if thousandths == 0 => Some(1000),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pick(value: &str) -> Language {
        Language::negotiate(value)
    }

    #[test]
    fn portuguese_ranges_choose_pt_br_and_others_fall_back_to_english() {
        for value in ["pt-BR", "pt", "PT-br", "pt-PT", "pt-BR,pt;q=0.9"] {
            assert_eq!(pick(value), Language::PtBr, "{value}");
        }
        for value in [
            "",
            "en",
            "en-US",
            "de",
            "fr-CA, de;q=0.5",
            "*",
            "x;q=abc",
            ",,,",
        ] {
            assert_eq!(pick(value), Language::En, "{value}");
        }
    }

    #[test]
    fn the_highest_quality_wins_and_the_first_on_a_tie() {
        assert_eq!(pick("pt-BR;q=0.9, en;q=0.8"), Language::PtBr);
        assert_eq!(pick("en;q=0.8, pt-BR;q=0.9"), Language::PtBr);
        assert_eq!(pick("pt-BR;q=0.5, en"), Language::En);
        assert_eq!(pick("de, pt;q=0.1"), Language::PtBr);
        assert_eq!(pick("en, pt"), Language::En);
        assert_eq!(pick("pt, en"), Language::PtBr);
        assert_eq!(pick("*;q=0.5, pt;q=0.4"), Language::En);
        assert_eq!(pick("pt-BR ; q=0.700 , en ; q=0.7"), Language::PtBr);
    }

    #[test]
    fn quality_zero_excludes_a_language_and_malformed_qualities_drop_the_range() {
        assert_eq!(pick("pt;q=0, en;q=0.1"), Language::En);
        assert_eq!(pick("pt;q=0"), Language::En);
        assert_eq!(pick("en;q=1.5, pt;q=0.2"), Language::PtBr);
        assert_eq!(pick("en;q=0.1234, pt;q=0.2"), Language::PtBr);
        assert_eq!(pick("en;q=, pt;q=0.2"), Language::PtBr);
    }

    #[test]
    fn qualities_read_to_the_thousandth() {
        assert_eq!(parse_quality("0"), Some(0));
        assert_eq!(parse_quality("0.5"), Some(500));
        assert_eq!(parse_quality("0.05"), Some(50));
        assert_eq!(parse_quality("1"), Some(1000));
        assert_eq!(parse_quality("1.000"), Some(1000));
        assert_eq!(parse_quality("1.001"), None);
        assert_eq!(parse_quality(".5"), None);
        assert_eq!(parse_quality("-0"), None);
    }
}
