#!/usr/bin/env bash
# Shipped text cites the papers (authors, year, section, equation), not internal labels, and reads as
# documentation, not as a work log: fail on the words that say otherwise, in every tracked file but this one.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
pattern='seed[ _-]?00[0-9]|\bissues? #?[0-9]+\b|\b(first|second|third|fourth|fifth) pass\b|as the issue (says|states|asks)|\.\./shared/'
if git grep -n -I -i -E "$pattern" -- ':!scripts/check_text.sh'; then
  echo "check_text: internal labels or work-log phrasing above (cite the paper: 'Verotti et al. 2016 §11 eq. 88')" >&2
  exit 1
fi
echo "check_text: no internal labels"
