// A constant subexpression that is not a finite number (`ln(0)` is −∞) is reported on it,
// instead of being emitted as code that does not compile.

model_dsl::model! {
    pub model LnZero {
        params { a }
        states { x }

        der(x) == -a * x + ln(0);
    }
}

fn main() {}
