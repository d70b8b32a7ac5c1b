//! Finding a message's translation in the catalogue (pure).
//!
//! The catalogue's templates are parsed once. A message is translated by the most
//! specific entry whose English template it matches (the one fixing the most
//! characters; the earlier on a tie) whose translation can be filled with the message's
//! values; a message no entry matches has no translation.

use super::Language;
use super::catalogue::{Entry, PT_BR};
use super::template::{Template, TemplateError};
use std::sync::LazyLock;

/// A catalogue entry with its templates parsed.
struct Parsed {
    en: Template,
    translation: Template,
}

impl Parsed {
    fn of(entry: &Entry) -> Result<Self, TemplateError> {
        Ok(Self {
            en: Template::parse(entry.en)?,
            translation: Template::parse(entry.pt_br)?,
        })
    }
}

/// The Portuguese catalogue, parsed (an entry that does not parse is left out; the
/// catalogue's own tests refuse it).
static PT_BR_PARSED: LazyLock<Vec<Option<Parsed>>> =
    LazyLock::new(|| PT_BR.iter().map(|e| Parsed::of(e).ok()).collect());

/// The index in [`PT_BR`] of the entry that translates `message`, and its translation.
#[must_use]
pub fn find(message: &str) -> Option<(usize, String)> {
    let mut best: Option<(usize, usize, String)> = None;
    for (index, parsed) in PT_BR_PARSED.iter().enumerate() {
        let Some(Parsed { en, translation }) = parsed else {
            continue;
        };
        let specificity = en.literal_chars();
        if best.as_ref().is_some_and(|(_, s, _)| *s >= specificity) {
            continue;
        }
        if let Some(text) = en.matches(message).and_then(|b| translation.fill(&b)) {
            best = Some((index, specificity, text));
        }
    }
    best.map(|(index, _, text)| (index, text))
}

/// `message` in `language`: itself in English, its catalogue translation otherwise
/// (`None` when the catalogue has none).
#[must_use]
pub fn translate(message: &str, language: Language) -> Option<String> {
    match language {
        Language::En => Some(message.to_string()),
        Language::PtBr => find(message).map(|(_, text)| text),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_is_translated_with_its_values_kept() {
        assert_eq!(
            translate("must be between 0.1 and 10, got 12", Language::PtBr).as_deref(),
            Some("deve estar entre 0.1 e 10; recebido 12")
        );
        assert_eq!(
            translate("must be between 0.1 and 10, got 12", Language::En).as_deref(),
            Some("must be between 0.1 and 10, got 12")
        );
    }

    #[test]
    fn the_most_specific_template_wins() {
        let generic = PT_BR
            .iter()
            .position(|e| e.en == "the body is not valid JSON: {reason}")
            .expect("the generic entry");
        let (index, text) = find("the body is not valid JSON: expected value").expect("found");
        assert_ne!(index, generic);
        assert_eq!(text, "o corpo não é JSON válido: era esperado um valor");
        let (index, _) =
            find("the body is not valid JSON: control character found").expect("found");
        assert_eq!(index, generic);
    }

    #[test]
    fn a_value_without_its_words_and_an_unknown_message_have_no_translation() {
        assert_eq!(
            translate("the job has already failed", Language::PtBr).as_deref(),
            Some("a tarefa já falhou")
        );
        assert_eq!(
            translate("the job has already exploded", Language::PtBr),
            None
        );
        assert_eq!(translate("something nobody wrote", Language::PtBr), None);
    }
}
