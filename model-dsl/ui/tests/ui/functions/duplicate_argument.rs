// A function with two arguments of the same name is reported at the second.

model_dsl::model! {
    pub model DupArg {
        fn f(a, a) { a }
        states { x }

        der(x) == -f(x, 1);
    }
}

fn main() {}
