// A raw identifier (`r#type`, a way around the keyword rule) is rejected on its token.

model_dsl::model! {
    pub model Raw {
        params { r#type }
        states { x }

        der(x) == -r#type * x;
    }
}

fn main() {}
